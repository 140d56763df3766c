// ictinus/core/lod.hpp: the LOD contract every module that picks a level of
// detail shares (pb_geometry's renderer, the CBH's cut, streaming's residency):
// which static buffer a cluster draws, and each vertex's geomorph weight.
// Header-only, no allocation; shaders/pb_geometry/lod.glsl is the same math on
// the GPU, and a test checks the two agree.
//
// Sander & Mitchell, "Progressive Buffers", SGP 2005, §4 (LOD bands and
// geomorph weights); the formulation below is docs/architecture.md "LOD bands":
//
//   Band boundaries in distance: d_0 = 0, d_i = k * 2^(i-1) for i >= 1 (each coarser
//   LOD has 1/4 of the vertices, twice the edge length, so serves twice the distance).
//   Band i is [d_i, d_{i+1}), width w_i. Its morph zone is its last fraction s:
//   [d_{i+1} - s w_i, d_{i+1}). A vertex of LOD i's buffer at distance d from the eye
//   is drawn at mix(fine, parent, t), t = clamp((d - (d_{i+1} - s w_i)) / (s w_i), 0, 1).
//   The coarsest LOD never morphs. A cluster with bounding sphere (c, r) draws the LOD
//   of the band holding its nearest point |eye - c| - r.
//
//   Constraint: 2 r <= (1 - s) k for every cluster. Then at a switch every vertex has
//   t = 1 in the finer buffer and t = 0 in the coarser (no pop), and neighbours that
//   differ by one LOD draw their shared boundary vertices at the same place (no crack).
//
// What k and s trade: a larger k keeps the finer LODs out to a larger distance (more
// triangles drawn, transitions farther away, so fewer of them visible); s is the
// fraction of each band spent morphing (a larger s: smoother, slower transitions, but
// a larger safe k, min_k = 2 r / (1 - s)). The samples default k to the larger of
// min_k and screen_k (LOD 0's edges span a few pixels where LOD 0 ends).
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>
#include <cmath>

namespace ictinus {

// Cluster spheres are padded by this relative amount when choosing a LOD, so
// float rounding of a vertex's distance (on the CPU or the GPU) never puts it
// nearer than the cluster's nearest point: t is exactly 0 or 1 at a switch.
inline constexpr float kLodRadiusPadding = 1.0f + 1e-4f;

// The distance from `eye` to the nearest point of a cluster's (padded) bounding
// sphere, 0 inside it: |eye - c| - r. The one expression every LOD decision uses,
// so a cluster and its CBH node, its residency and its draw never disagree
// (a disagreement is a crack).
inline float nearest_point_distance(const Sphere& bounds, const vec3& eye) {
  return std::max(glm::length(eye - bounds.center) - bounds.radius * kLodRadiusPadding, 0.0f);
}

struct LodBands {
  float k = 1.0f;     // distance scale: where LOD 0 ends
  float s = 0.5f;     // morph zone: last fraction of each band, in (0, 1)
  int lod_count = 5;  // number of static buffers per cluster

  // d_i: where band i starts. O(1).
  float band_start(int i) const { return i <= 0 ? 0.0f : k * std::exp2(static_cast<float>(i - 1)); }

  // The band that holds `distance`, clamped to the coarsest LOD.
  int band_of(float distance) const {
    if (distance < k) return 0;
    const int band = 1 + static_cast<int>(std::floor(std::log2(distance / k)));
    return std::min(band, lod_count - 1);
  }

  // The LOD a cluster draws: the band of its nearest point to the eye.
  int cluster_lod(const Sphere& bounds, const vec3& eye) const { return band_of(nearest_point_distance(bounds, eye)); }

  // What a shader needs to geomorph LOD `lod`: t = clamp((d - morph_start) * inv_zone, 0, 1).
  // Computed once per draw on the CPU, so CPU and GPU use the same constants.
  struct Morph {
    float morph_start;  // d_{lod+1} - s * w_lod
    float inv_zone;     // 1 / (s * w_lod); 0 for the coarsest LOD (never morphs)
  };
  Morph morph(int lod) const {
    if (lod >= lod_count - 1) return {0.0f, 0.0f};
    const float end = band_start(lod + 1);
    const float zone = s * (end - band_start(lod));
    return {end - zone, 1.0f / zone};
  }

  // Geomorph weight of a vertex of LOD `lod`'s buffer at `distance` from the eye:
  // 0 draws the vertex itself, 1 its parent in LOD lod + 1.
  // The same expression as shaders/pb_geometry/lod.glsl.
  static float morph_weight(const Morph& m, float distance) {
    return std::clamp((distance - m.morph_start) * m.inv_zone, 0.0f, 1.0f);
  }
  float morph_weight(int lod, float distance) const { return morph_weight(morph(lod), distance); }

  // The largest cluster radius for which the no-pop / no-crack proofs hold.
  float max_cluster_radius() const { return 0.5f * (1.0f - s) * k / kLodRadiusPadding; }

  // The smallest k that keeps clusters of radius `radius` safe for this s.
  static float min_k(float radius, float s) { return 2.0f * radius * kLodRadiusPadding / (1.0f - s); }

  // The band size at which LOD 0's edges (mean length `edge`) span `pixels` pixels where
  // LOD 0 ends, for a camera of vertical field of view `fov_y` (radians) over
  // `viewport_height` pixels: an edge e at distance d spans e H / (2 d tan(fov_y / 2))
  // pixels. Each coarser LOD's edges are twice as long and its band starts twice as
  // far, so with this k every band ends where its edges have shrunk to `pixels` on
  // the screen: the screen's bound on k (finer than this, the detail is not visible).
  // Use max(min_k(r, s), screen_k(...)), since the safe k comes first.
  static float screen_k(float edge, float fov_y, int viewport_height, float pixels) {
    return edge * 0.5f * float(viewport_height) / std::tan(0.5f * fov_y) / pixels;
  }

  // The mean edge length of `triangles` equilateral triangles covering `area`: an
  // equilateral triangle of edge e has area sqrt(3) e^2 / 4, so e = sqrt(4 A / (sqrt(3) T)).
  // 0 without triangles. The estimate of LOD 0's edge length screen_k() takes.
  static float mean_edge_length(double area, double triangles) {
    return triangles > 0.0 && area > 0.0 ? float(std::sqrt(4.0 * area / (std::sqrt(3.0) * triangles))) : 0.0f;
  }
};

}  // namespace ictinus
