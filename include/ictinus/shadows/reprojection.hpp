// ictinus/shadows/reprojection.hpp: the reprojection cache that amortizes the
// shadow filter over frames (Nehab, Sander, Lawrence, Tatarchuk & Isidoro, "Accelerating
// Real-Time Shading with Reverse Reprojection Caching", Graphics Hardware 2007; the
// talk's "Reusing shadow map tests"). shaders/shadows/reprojection.glsl is the same
// math in GLSL, function for function (its plane_view_depths does a footprint's four
// pixels at once). Runtime header: GLM + core only, allocates nothing.
//
// Frame k takes tap subset k % 4 of the 16-tap disk (pcf.hpp). The cache keeps, per
// pixel, the last result of each of the four subsets for the surface point there,
// so their mean is the 16-tap filter once all four are known. Each frame, per pixel:
//   1. reconstruct the pixel's world point from its depth (world_from_depth);
//   2. project it with the previous frame's view-projection (reproject): off-screen
//      means no history;
//   3. gather the four history pixels around that position (history_footprint),
//      bilinearly, keeping only those whose stored view depth lies on the point's
//      tangent plane (plane_view_depth, history_matches): the others saw another
//      surface (a disocclusion, the far side of a silhouette or of a crease);
//   4. replace this frame's subset with its fresh result (refresh_subset), and
//      output the mean of the four subsets, corrected by how much this frame's
//      subset changed since it was last computed (combine_subsets);
//   5. store the subsets and the point's current view depth as the next history.
//
// Why four results and not one running mean: a running mean resamples its history
// every frame for as long as it remembers, and a resampling either rounds the motion
// (nearest: under half a pixel a frame, the history sticks to the screen and smears
// the shadow along the motion) or blurs (bilinear: a blur per frame, adding up). Here
// every value is at most four frames old, and a still pixel holds exactly the 16-tap
// result from its fourth frame on. Why the correction: a shadow edge narrower than
// a pixel is blurred by even one resampling, but it is blurred in the old value of
// this frame's subset as much as in the others; adding (fresh - old) of that one
// subset to the old mean puts the edge back where this frame's taps see it.
//
// Conventions: OpenGL clip space; uv in [0, 1] with (0, 0) the first pixel's
// corner; window depth in [0, 1]; "view depth" is clip w, the distance along the
// view axis for a perspective projection (> 0 in front of the camera).
#pragma once

#include <ictinus/core/math.hpp>

#include <algorithm>
#include <cmath>

namespace ictinus::shadows {

// The world point at screen position `uv` with window depth `depth` (1 is the far
// plane: no geometry; callers skip those pixels).
inline vec3 world_from_depth(const mat4& inverse_view_projection, const vec2& uv, float depth) {
  const vec4 p = inverse_view_projection * vec4(vec3(uv, depth) * 2.0f - 1.0f, 1.0f);
  return vec3(p) / p.w;
}

struct Reprojected {
  vec2 uv{0.0f};           // where the point was on the previous frame's screen
  float view_depth = 0;    // its view depth in the previous frame
  bool on_screen = false;  // in front of the previous camera and inside [0, 1)^2
};

inline Reprojected reproject(const mat4& previous_view_projection, const vec3& world) {
  const vec4 clip = previous_view_projection * vec4(world, 1.0f);
  Reprojected r;
  r.view_depth = clip.w;
  if (!(clip.w > 0.0f)) return r;
  r.uv = vec2(clip.x, clip.y) / clip.w * 0.5f + 0.5f;
  r.on_screen = r.uv.x >= 0.0f && r.uv.x < 1.0f && r.uv.y >= 0.0f && r.uv.y < 1.0f;
  return r;
}

// The 2x2 history pixels around a reprojected uv: the first one (clamp its
// neighbours to the image) and the bilinear fraction towards the others.
struct HistoryFootprint {
  ivec2 base{0};
  vec2 fraction{0.0f};
};

inline HistoryFootprint history_footprint(const vec2& uv, const ivec2& size) {
  const vec2 texel = uv * vec2(size) - 0.5f;
  const vec2 base = glm::floor(texel);
  return {ivec2(base), texel - base};
}

// The history pixel at corner (i, j) of the footprint, i, j in {0, 1}, and its weight.
inline ivec2 footprint_pixel(const HistoryFootprint& f, int i, int j, const ivec2& size) {
  return glm::clamp(f.base + ivec2(i, j), ivec2(0), size - 1);
}
inline float footprint_weight(const HistoryFootprint& f, int i, int j) {
  return (i == 1 ? f.fraction.x : 1.0f - f.fraction.x) * (j == 1 ? f.fraction.y : 1.0f - f.fraction.y);
}

// The previous camera, as the history test needs it: its eye and the rays through
// its pixels, from its view-projection alone.
struct PreviousCamera {
  mat4 inverse_view_projection{1.0f};
  vec3 eye{0.0f};
  vec4 row3{0.0f};  // row 3 of the view-projection: clip w (view depth) = dot(row3, (p, 1))
};

inline PreviousCamera previous_camera(const mat4& view_projection) {
  PreviousCamera c;
  c.inverse_view_projection = glm::inverse(view_projection);
  // Clip (0, 0, z, 0) maps back to the eye for every z: column 2 of the inverse.
  const vec4 eye = c.inverse_view_projection[2];
  c.eye = vec3(eye) / eye.w;
  c.row3 = vec4(view_projection[0][3], view_projection[1][3], view_projection[2][3], view_projection[3][3]);
  return c;
}

// The view depth, in the previous frame, of the point where the previous camera's
// ray through `uv` meets the plane through `point` with unit normal `normal`; 0
// when the ray runs along the plane or meets it behind the eye.
inline float plane_view_depth(const PreviousCamera& c, const vec2& uv, const vec3& point, const vec3& normal) {
  const vec4 far = c.inverse_view_projection * vec4(uv * 2.0f - 1.0f, 1.0f, 1.0f);
  const vec3 ray = vec3(far) / far.w - c.eye;
  const float along = glm::dot(normal, ray);
  if (std::abs(along) < 1e-12f) return 0.0f;
  const float s = glm::dot(normal, point - c.eye) / along;
  // Clip w is 0 at the eye and linear along the ray.
  return s > 0.0f ? s * glm::dot(vec3(c.row3), ray) : 0.0f;
}

// True when the history's stored view depth is on the point's own surface: within
// relative `tolerance` (e.g. 0.01 for 1%) of `expected_view_depth`, the depth that
// the point's tangent plane has at that history pixel (plane_view_depth). Comparing
// with the plane, not with the point's own depth, keeps every neighbour of a
// surface seen at a grazing angle, where one pixel's step in depth is more than the
// tolerance, and rejects a neighbour on another surface at the same depth (the
// other side of a crease). A stored depth <= 0 marks "no history" (background, or
// never written), an expected depth <= 0 a plane the ray does not meet.
inline bool history_matches(float stored_view_depth, float expected_view_depth, float tolerance) {
  return stored_view_depth > 0.0f && expected_view_depth > 0.0f &&
         std::abs(stored_view_depth - expected_view_depth) <= tolerance * expected_view_depth;
}

// A subset's value in the cache when it is not known (never computed, or its
// history was rejected). Known values are shadow factors in [0, 1].
inline constexpr float kUnknownSubset = -1.0f;
// Below this much of the footprint's weight a subset counts as unknown: the pixels
// that matched are too far from the point to stand for it.
inline constexpr float kMinFootprintWeight = 0.25f;

// The bilinear gather of the four subsets over a footprint's matching pixels, each
// subset over the pixels where it is known.
struct SubsetGather {
  vec4 sum{0.0f};
  vec4 weight{0.0f};

  void add(const vec4& stored_subsets, float w) {
    for (int c = 0; c < 4; ++c)
      if (stored_subsets[c] >= 0.0f) {
        sum[c] += w * stored_subsets[c];
        weight[c] += w;
      }
  }
  vec4 result() const {
    vec4 r;
    for (int c = 0; c < 4; ++c) r[c] = weight[c] >= kMinFootprintWeight ? sum[c] / weight[c] : kUnknownSubset;
    return r;
  }
};

// The subsets with subset `index` (0..3) replaced by this frame's `current` result.
inline vec4 refresh_subset(vec4 subsets, int index, float current) {
  subsets[index] = current;
  return subsets;
}

struct SubsetMean {
  float value = 1.0f;  // the shadow factor: 1 lit, 0 shadowed
  int known = 0;       // how many of the four subsets it averages
};

// The mean of the known subsets: with all four, the 16-tap filter.
inline SubsetMean subset_mean(const vec4& subsets) {
  SubsetMean m{0.0f, 0};
  for (int c = 0; c < 4; ++c)
    if (subsets[c] >= 0.0f) {
      m.value += subsets[c];
      ++m.known;
    }
  m.value = m.known > 0 ? m.value / float(m.known) : 1.0f;
  return m;
}

// This frame's factor from the gathered history and this frame's result `current`
// for subset `index`. When the history knows that subset, the mean of the gathered
// subsets plus the change of that one, (current - its old value), clamped to [0, 1];
// else the mean of the known subsets with the current one. `known` counts the
// subsets after the refresh. A still pixel gets the 16-tap mean either way.
inline SubsetMean combine_subsets(const vec4& gathered, int index, float current) {
  SubsetMean with_current = subset_mean(refresh_subset(gathered, index, current));
  if (gathered[index] < 0.0f) return with_current;
  with_current.value = std::clamp(subset_mean(gathered).value + (current - gathered[index]), 0.0f, 1.0f);
  return with_current;
}

}  // namespace ictinus::shadows
