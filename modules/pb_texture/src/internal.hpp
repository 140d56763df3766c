// Private helpers of pb_texture: the stretch of one triangle, the optimizer.
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>
#include <thread>
#include <vector>

namespace ictinus::pb_texture::detail {

// Sander et al. 2001 §3: for the affine map S from UV triangle (p1, p2, p3) to the
// 3D triangle (q1, q2, q3), with Ss = dS/ds and St = dS/dt,
// L2^2 = (|Ss|^2 + |St|^2) / 2. area_uv is signed (<= 0: flipped or degenerate,
// l2_squared is then meaningless).
struct StretchTerms {
  double area_3d = 0.0;
  double area_uv = 0.0;
  double l2_squared = 0.0;
};
inline StretchTerms stretch_terms(const vec3& q1f, const vec3& q2f, const vec3& q3f, const vec2& p1, const vec2& p2,
                                  const vec2& p3) {
  const glm::dvec3 q1(q1f), q2(q2f), q3(q3f);
  const double s1 = p1.x, t1 = p1.y, s2 = p2.x, t2 = p2.y, s3 = p3.x, t3 = p3.y;
  StretchTerms r;
  r.area_uv = 0.5 * ((s2 - s1) * (t3 - t1) - (s3 - s1) * (t2 - t1));
  r.area_3d = 0.5 * glm::length(glm::cross(q2 - q1, q3 - q1));
  if (!(r.area_uv > 0.0)) return r;
  const glm::dvec3 ss = (q1 * (t2 - t3) + q2 * (t3 - t1) + q3 * (t1 - t2)) / (2.0 * r.area_uv);
  const glm::dvec3 st = (q1 * (s3 - s2) + q2 * (s1 - s3) + q3 * (s2 - s1)) / (2.0 * r.area_uv);
  r.l2_squared = 0.5 * (glm::dot(ss, ss) + glm::dot(st, st));
  return r;
}

// uv_overlap (charts.hpp) of triangles `tri` and boundary loop `loop` (local ids into `uv`).
double uv_overlap(std::span<const std::uint32_t> tri, std::span<const glm::dvec2> uv,
                  std::span<const std::uint32_t> loop);

// Minimizes the chart's L2 stretch (charts.hpp step 5) in place and fills
// chart.stretch_initial, chart.stretch and chart.levels. Never flips a UV
// triangle nor folds the chart over itself (uv_overlap stays 0); corners stay.
// hierarchical: coarse-to-fine (stretch.cpp), `passes` sweeps per level; else
// `passes` sweeps over the chart itself.
void optimize_stretch(const Mesh& mesh, Chart& chart, int passes, bool hierarchical, std::uint32_t seed);

// charts.hpp step 7 (pack.cpp): fills set.texture_sizes and set.texture from
// set.chart_cluster and the charts' areas; a cluster of several charts gets them
// Tetris-packed, its charts' uvs rewritten into its texture. Errors ("options:
// ..."): a layout out of range; ("layout: ...") charts that fit no texture.
Result<void> layout_textures(const Mesh& mesh, ChartSet& set, const TextureLayout& layout, int threads);

// The side, in texels, of the grid of a cluster texture's coarsest texels (those
// no two charts share): size >> (lod_count - 1), one more level with occlusion.
int layout_grid(int size, const TextureLayout& layout);

// Per texel of that grid (row-major): the chart of the cluster whose mask holds it,
// or UINT32_MAX. `charts`: the cluster's charts (ids into set.charts).
std::vector<std::uint32_t> layout_owners(const Mesh& mesh, const ChartSet& set, std::span<const std::uint32_t> charts,
                                         int grid);

}  // namespace ictinus::pb_texture::detail
