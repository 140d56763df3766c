// L2 stretch minimization (Sander, Snyder, Gortler & Hoppe, "Texture Mapping
// Progressive Meshes", SIGGRAPH 2001, §3-4): the chart's stretch is
// sum_T A3d(T) L2(T)^2 over a fixed total UV area (the outline does not move), so
// each vertex can be moved on its own to lower the stretch of its one ring. Each
// pass visits every movable vertex once and line-searches along one direction: a
// random one for interior vertices (the paper's "random search direction"), the
// segment for boundary vertices that are not corners (so the outline keeps its
// straight sides). A step that makes any UV triangle of the ring flipped or
// degenerate has infinite cost and is never taken.
#include "internal.hpp"

#include <ictinus/core/hash.hpp>

#include <cmath>
#include <limits>

namespace ictinus::pb_texture::detail {
namespace {

constexpr double kMinUvArea = 1e-10;  // a ring triangle smaller than this counts as degenerate


}  // namespace

void optimize_stretch(const Mesh& mesh, Chart& chart, int passes, std::uint32_t seed) {
  const std::size_t n = chart.vertices.size();
  auto local = [&](std::uint32_t v) {
    return std::uint32_t(std::lower_bound(chart.vertices.begin(), chart.vertices.end(), v) - chart.vertices.begin());
  };
  std::vector<std::uint32_t> tri(3 * chart.triangles.size());
  for (std::size_t i = 0; i < chart.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) tri[3 * i + k] = local(mesh.indices[3 * chart.triangles[i] + k]);
  auto chart_stretch = [&] {
    std::vector<vec2> corner_uvs(tri.size());
    for (std::size_t i = 0; i < tri.size(); ++i) corner_uvs[i] = chart.uvs[tri[i]];
    return l2_stretch(mesh, chart.triangles, corner_uvs);
  };
  chart.stretch_initial = chart_stretch();
  chart.stretch = chart.stretch_initial;
  if (passes <= 0) return;

  // Incident triangles per local vertex (CSR).
  std::vector<std::uint32_t> begin(n + 1, 0), ring(tri.size());
  for (std::uint32_t v : tri) ++begin[v + 1];
  for (std::size_t v = 0; v < n; ++v) begin[v + 1] += begin[v];
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t i = 0; i < tri.size(); ++i) ring[fill[tri[i]]++] = std::uint32_t(i / 3);

  // Movable vertices and, for boundary ones, their segment's direction.
  std::vector<std::uint8_t> is_corner(n, 0);
  std::vector<glm::dvec2> slide(n, glm::dvec2(0.0));
  std::vector<std::uint8_t> on_boundary(n, 0);
  for (std::uint32_t v : chart.corners) is_corner[local(v)] = 1;
  const std::size_t m = chart.boundary.size();
  for (std::size_t j = 0; j < m; ++j) {
    const std::uint32_t v = local(chart.boundary[j]);
    on_boundary[v] = 1;
    const glm::dvec2 d = glm::dvec2(chart.uvs[local(chart.boundary[(j + 1) % m])]) -
                         glm::dvec2(chart.uvs[local(chart.boundary[(j + m - 1) % m])]);
    const double length = glm::length(d);
    slide[v] = length > 0.0 ? d / length : glm::dvec2(0.0);
  }

  std::vector<glm::dvec2> uv(n);
  for (std::size_t v = 0; v < n; ++v) uv[v] = glm::dvec2(chart.uvs[v]);
  std::vector<vec3> q(n);
  for (std::size_t v = 0; v < n; ++v) q[v] = mesh.positions[chart.vertices[v]];

  // The stretch of v's ring with v at p.
  auto ring_energy = [&](std::uint32_t v, const glm::dvec2& p) {
    double energy = 0.0;
    for (std::uint32_t r = begin[v]; r < begin[v + 1]; ++r) {
      const std::uint32_t* t = &tri[3 * std::size_t(ring[r])];
      vec2 corner[3];
      for (int k = 0; k < 3; ++k) corner[k] = vec2(t[k] == v ? p : uv[t[k]]);
      const StretchTerms s = stretch_terms(q[t[0]], q[t[1]], q[t[2]], corner[0], corner[1], corner[2]);
      if (!(s.area_uv > kMinUvArea)) return std::numeric_limits<double>::infinity();
      energy += s.area_3d * s.l2_squared;
    }
    return energy;
  };

  constexpr double kSteps[] = {1.0, -1.0, 0.5, -0.5, 0.25, -0.25, 0.125, -0.125, 0.0625, -0.0625};
  for (int pass = 0; pass < passes; ++pass) {
    for (std::uint32_t v = 0; v < n; ++v) {
      if (is_corner[v]) continue;
      glm::dvec2 direction;
      if (on_boundary[v]) {
        direction = slide[v];
      } else {
        const double angle = double(hash32(seed * 0x9e3779b9u ^ hash32(std::uint32_t(pass) * 7919u + v))) *
                             (6.283185307179586 / 4294967296.0);
        direction = glm::dvec2(std::cos(angle), std::sin(angle));
      }
      if (direction == glm::dvec2(0.0)) continue;
      // Step scale: half the mean UV length of v's edges.
      double length = 0.0;
      int edges = 0;
      for (std::uint32_t r = begin[v]; r < begin[v + 1]; ++r) {
        const std::uint32_t* t = &tri[3 * std::size_t(ring[r])];
        for (int k = 0; k < 3; ++k)
          if (t[k] != v) length += glm::length(uv[t[k]] - uv[v]), ++edges;
      }
      if (edges == 0) continue;
      const double h = 0.5 * length / edges;
      double best = ring_energy(v, uv[v]);
      glm::dvec2 best_p = uv[v];
      for (double step : kSteps) {
        const glm::dvec2 p = uv[v] + direction * (step * h);
        const double e = ring_energy(v, p);
        if (e < best) best = e, best_p = p;
      }
      uv[v] = best_p;
    }
  }
  // Keep the float UVs only if they are still valid in float (they are unless a
  // triangle was within rounding of degenerate) and the stretch did not grow.
  std::vector<vec2> before = chart.uvs;
  for (std::size_t v = 0; v < n; ++v)
    if (!is_corner[v]) chart.uvs[v] = vec2(uv[v]);
  const double after = chart_stretch();
  if (after <= chart.stretch_initial)
    chart.stretch = after;
  else
    chart.uvs = std::move(before);
}

}  // namespace ictinus::pb_texture::detail
