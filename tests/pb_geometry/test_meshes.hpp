// Procedural meshes for the pb_geometry tests, and one cached load per real mesh.
#pragma once

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

namespace ictinus::pb_geometry::testing_meshes {

// A closed icosphere of radius 1: 20 * 4^subdivisions triangles.
inline Mesh icosphere(int subdivisions) {
  Mesh m;
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  m.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (vec3& p : m.positions) p = glm::normalize(p);
  m.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,  11, 10, 2,  10, 7, 6, 7, 1, 8,
               3, 9,  4, 3, 4, 2, 3, 2, 6, 3, 6, 8,  3, 8,  9,  4, 9, 5, 2, 4,  11, 6,  2,  10, 8,  6, 7, 9, 8, 1};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      m.positions.push_back(glm::normalize(m.positions[a] + m.positions[b]));
      return midpoints[key] = std::uint32_t(m.positions.size() - 1);
    };
    std::vector<std::uint32_t> next;
    for (std::size_t i = 0; i < m.indices.size(); i += 3) {
      const std::uint32_t a = m.indices[i], b = m.indices[i + 1], c = m.indices[i + 2];
      const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    m.indices = std::move(next);
  }
  compute_vertex_normals(m);
  return m;
}

// An open n x n grid over [0,1]^2, gently curved, with UVs = (x, y): a one-border
// mesh with texture coordinates.
inline Mesh uv_grid(int n) {
  Mesh m;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      const float u = float(x) / float(n), v = float(y) / float(n);
      m.positions.push_back({u, v, 0.1f * std::sin(6.0f * u) * std::cos(5.0f * v)});
      m.uvs.push_back({u, v});
    }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const std::uint32_t i = std::uint32_t(y * (n + 1) + x), r = i + 1, u = i + std::uint32_t(n + 1), ur = u + 1;
      m.indices.insert(m.indices.end(), {i, r, ur, i, ur, u});
    }
  compute_vertex_normals(m);
  return m;
}

// A latitude-longitude sphere with UVs: the u = 0 and u = 1 columns are separate
// vertices at the same positions (a UV seam), the poles single vertices. Closed
// as a surface, open along the seam as a mesh.
inline Mesh uv_sphere(int rings, int segments) {
  Mesh m;
  m.positions.push_back({0, 1, 0});
  m.uvs.push_back({0.5f, 0.0f});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float theta = 3.14159265f * float(r) / float(rings);
      const float phi = 2.0f * 3.14159265f * float(s % segments) / float(segments);
      m.positions.push_back({std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)});
      m.uvs.push_back({float(s) / float(segments), float(r) / float(rings)});
    }
  m.positions.push_back({0, -1, 0});
  m.uvs.push_back({0.5f, 1.0f});
  const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
  auto at = [&](int r, int s) { return std::uint32_t(1 + (r - 1) * (segments + 1) + s); };
  for (int s = 0; s < segments; ++s) {
    m.indices.insert(m.indices.end(), {0, at(1, s), at(1, s + 1)});
    m.indices.insert(m.indices.end(), {south, at(rings - 1, s + 1), at(rings - 1, s)});
    for (int r = 1; r + 1 < rings; ++r)
      m.indices.insert(m.indices.end(),
                       {at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s), at(r + 1, s + 1), at(r, s + 1)});
  }
  compute_vertex_normals(m);
  return m;
}

inline const Mesh& real_mesh(const std::string& name) {
  static std::map<std::string, Mesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  auto mesh = load_mesh(std::filesystem::path(ICTINUS_DATA_DIR) / "meshes" / name);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().message);
  return cache[name] = mesh.ok() ? std::move(mesh.value()) : Mesh{};
}

}  // namespace ictinus::pb_geometry::testing_meshes
