// ictinus/shadows/reprojection.hpp: the reprojection cache that amortizes the
// shadow filter over frames (Nehab, Sander, Lawrence, Tatarchuk & Isidoro, "Accelerating
// Real-Time Shading with Reverse Reprojection Caching", Graphics Hardware 2007; the
// talk's "Reusing shadow map tests"). shaders/shadows/reprojection.glsl is the same
// math in GLSL, line for line. Runtime header: GLM + core only, allocates nothing.
//
// Each frame, per pixel:
//   1. reconstruct the pixel's world point from its depth (world_from_depth);
//   2. project it with the previous frame's view-projection (reproject): off-screen
//      means no history;
//   3. compare the view depth stored in the history with the point's depth in the
//      previous view (history_matches): a mismatch means the point was hidden last
//      frame (a disocclusion) and the history belongs to another surface;
//   4. blend this frame's few-tap result into the history (blend_history): a running
//      mean over up to max_count frames, then an exponential average with weight
//      1 / max_count: Nehab et al.'s recursive filter;
//   5. store the new value and the point's current view depth as the next history.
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

// The history pixel a reprojected uv reads (nearest: a bilinear fetch would mix
// surfaces across a silhouette).
inline ivec2 history_pixel(const vec2& uv, const ivec2& size) {
  return glm::clamp(ivec2(glm::floor(uv * vec2(size))), ivec2(0), size - 1);
}

// True when the history's stored view depth is the point's own (relative
// `tolerance`, e.g. 0.01 for 1%): the same surface was there last frame. A stored
// depth <= 0 marks "no history" (background, or never written).
inline bool history_matches(float stored_view_depth, float expected_view_depth, float tolerance) {
  return stored_view_depth > 0.0f &&
         std::abs(stored_view_depth - expected_view_depth) <= tolerance * expected_view_depth;
}

struct CacheEntry {
  float value = 1.0f;  // the shadow factor: 1 lit, 0 shadowed
  float count = 0.0f;  // how many frames it averages (0: none)
};

// One step of the recursive filter: with no history (count 0) the new value alone;
// else the running mean over min(count + 1, max_count) frames. For a static pixel fed
// a periodic sequence of period p with max_count a multiple of p, the result after
// max_count frames is exactly the sequence's mean.
inline CacheEntry blend_history(const CacheEntry& history, float current, float max_count) {
  const float n = std::min(history.count + 1.0f, std::max(max_count, 1.0f));
  return {history.value + (current - history.value) / n, n};
}

}  // namespace ictinus::shadows
