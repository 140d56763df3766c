// ictinus/core/mesh.hpp: the one indexed triangle mesh every module consumes.
// Its readers and writers are core_io's (ictinus/core/mesh_io.hpp), the
// operations on it ictinus/core/mesh_ops.hpp.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/math.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ictinus {

struct Material {
  std::string name;
  vec4 base_color{1.0f};      // linear RGBA factor
  Image8 base_color_texture;  // empty when the material has none; RGBA, sRGB-encoded
};

struct Mesh {
  std::vector<vec3> positions;
  std::vector<vec3> normals;                      // empty, or one unit normal per vertex
  std::vector<vec2> uvs;                          // empty, or one per vertex (v = 0 at the image's top row)
  std::vector<vec4> colors;                       // empty, or one linear RGBA per vertex
  std::vector<std::uint32_t> indices;             // three per triangle, counter-clockwise = front
  std::vector<std::uint32_t> triangle_materials;  // empty, or one index into `materials` per triangle
  std::vector<Material> materials;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return indices.size() / 3; }
  Aabb bounds() const { return Aabb::of(positions); }
};

// Edge-use statistics of a triangle mesh, by vertex index.
struct MeshTopology {
  std::size_t boundary_edges = 0;        // used by one triangle
  std::size_t non_manifold_edges = 0;    // used by three or more triangles
  std::size_t inconsistent_edges = 0;    // used by two triangles in the same direction (orientation flips)
  std::size_t degenerate_triangles = 0;  // a repeated index or zero area
  // The first offending edges, by (smaller, larger) vertex index; meaningful when the count is non-zero.
  std::array<std::uint32_t, 2> first_non_manifold_edge{};
  std::array<std::uint32_t, 2> first_inconsistent_edge{};
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
};

// What repair_manifold() changed.
struct ManifoldRepair {
  std::size_t duplicate_triangles = 0;  // dropped: the same three vertices as an earlier triangle
  std::size_t split_vertices = 0;       // copies made so that each vertex's triangles form one fan
  std::size_t detached_triangles = 0;   // given vertices of their own (a leftover shared edge)
  std::size_t total() const { return duplicate_triangles + split_vertices + detached_triangles; }
};

}  // namespace ictinus
