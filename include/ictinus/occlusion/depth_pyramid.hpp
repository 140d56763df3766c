// ictinus/occlusion/depth_pyramid.hpp: the depth pyramid (hierarchical Z) of
// two-pass occlusion culling, and the test of a bounding box against it: the CPU
// reference of shaders/occlusion/pyramid.comp and cull_boxes.comp (GlDepthPyramid,
// gl_depth_pyramid.hpp). Runtime header: GLM + core only, allocates nothing.
//
// Two-pass culling (two_pass.hpp): draw what was visible last frame, build the
// pyramid from that depth, test every bounding box against it and draw what passes
// and is not drawn yet; what was hidden by last frame's geometry but is visible now
// is drawn in the second pass, so no frame shows a hole, however fast the camera moves.
//
// The pyramid: level 0 is the depth buffer's window depth (0 near, 1 far); each level
// above is floor(w / 2) x floor(h / 2) (at least 1: GL's mip levels), each texel the
// FARTHEST depth of the 2x2 texels below it, and at an odd edge of the level below of
// its last row or column too, so a texel bounds every depth it covers: level-0 pixel p
// lies in level-l texel min(p >> l, last).
// A box is hidden when its nearest depth is behind the farthest depth of every texel
// its screen rectangle touches, at the level where that rectangle spans at most
// kPyramidTestSpan texels a side.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>
#include <cmath>

namespace ictinus::occlusion {

// The pyramid's level count for a `size` depth buffer: down to 1x1.
inline int pyramid_levels(ivec2 size) {
  int levels = 1;
  while (size.x > 1 || size.y > 1) {
    size = glm::max(size / 2, ivec2(1));
    ++levels;
  }
  return levels;
}

// Level `level`'s size.
inline ivec2 pyramid_level_size(ivec2 size, int level) { return glm::max(size >> level, ivec2(1)); }

// Where a box falls on the screen: the rectangle of its projection (uv in [0, 1],
// (0, 0) the first pixel's corner) and its nearest window depth, both exact (a box is
// the hull of its corners). `testable` is false when a corner is behind the eye's near
// side (w <= 0): such a box is never culled.
struct Footprint {
  vec2 uv_min{0.0f}, uv_max{0.0f};
  float nearest_depth = 0.0f;
  bool testable = false;
};

inline Footprint box_footprint(const mat4& view_projection, const Aabb& box) {
  Footprint f;
  f.uv_min = vec2(1e30f);
  f.uv_max = vec2(-1e30f);
  f.nearest_depth = 1.0f;
  for (int k = 0; k < 8; ++k) {
    const vec3 corner(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z);
    const vec4 clip = view_projection * vec4(corner, 1.0f);
    if (!(clip.w > 1e-6f)) return f;
    const vec3 ndc = vec3(clip) / clip.w;
    f.uv_min = glm::min(f.uv_min, vec2(ndc) * 0.5f + 0.5f);
    f.uv_max = glm::max(f.uv_max, vec2(ndc) * 0.5f + 0.5f);
    f.nearest_depth = std::min(f.nearest_depth, ndc.z * 0.5f + 0.5f);
  }
  f.testable = true;
  return f;
}

// The level and texel range a footprint is tested over in a pyramid of a `size`
// depth buffer: the lowest level at which the rectangle is at most
// kPyramidTestSpan texels wide and high, so that it touches at most
// (kPyramidTestSpan + 1)^2 texels.
inline constexpr int kPyramidTestSpan = 4;  // cull_boxes.comp's OCCLUSION_CULL_SPAN
struct PyramidRect {
  int level = 0;
  ivec2 first{0}, last{0};  // inclusive, clamped to the level
};

inline PyramidRect pyramid_rect(const Footprint& f, ivec2 size, int levels) {
  const vec2 uv_min = glm::clamp(f.uv_min, vec2(0.0f), vec2(1.0f));
  const vec2 uv_max = glm::clamp(f.uv_max, vec2(0.0f), vec2(1.0f));
  const vec2 pixels = (uv_max - uv_min) * vec2(size);
  const float span = std::max(pixels.x, pixels.y);
  PyramidRect r;
  r.level = std::clamp(int(std::ceil(std::log2(std::max(span / float(kPyramidTestSpan), 1.0f)))), 0, levels - 1);
  const ivec2 level_size = pyramid_level_size(size, r.level);
  // Level-0 pixel p lies in level-l texel p >> l.
  r.first = glm::clamp(ivec2(glm::floor(uv_min * vec2(size))) >> r.level, ivec2(0), level_size - 1);
  r.last = glm::clamp(ivec2(glm::floor(uv_max * vec2(size))) >> r.level, ivec2(0), level_size - 1);
  return r;
}

// True when the box is hidden: `farthest(level, texel)` reads the pyramid.
template <class Farthest>
bool occluded(const Footprint& f, ivec2 size, int levels, Farthest&& farthest) {
  if (!f.testable || f.uv_max.x < 0.0f || f.uv_max.y < 0.0f || f.uv_min.x > 1.0f || f.uv_min.y > 1.0f)
    return false;  // off screen: the frustum's business, not the pyramid's
  const PyramidRect r = pyramid_rect(f, size, levels);
  float far_depth = 0.0f;
  for (int y = r.first.y; y <= r.last.y; ++y)
    for (int x = r.first.x; x <= r.last.x; ++x) far_depth = std::max(far_depth, farthest(r.level, ivec2(x, y)));
  return f.nearest_depth > far_depth;
}

}  // namespace ictinus::occlusion
