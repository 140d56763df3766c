// ictinus/occlusion/depth_pyramid.hpp: the depth pyramid (hierarchical Z) of
// two-pass occlusion culling, and the test of a bounding sphere against it: the CPU
// reference of shaders/occlusion/pyramid.comp and cull_spheres.comp (GlDepthPyramid,
// gl_depth_pyramid.hpp). Runtime header: GLM + core only, allocates nothing.
//
// Two-pass culling (as current cluster renderers do it): draw what was visible last
// frame, build the pyramid from that depth, test everything else against it and draw
// what passes; what was hidden by last frame's geometry but is visible now is drawn in
// the second pass, so no frame shows a hole, however fast the camera moves.
//
// The pyramid: level 0 is the depth buffer's window depth (0 near, 1 far); each level
// above is floor(w / 2) x floor(h / 2) (at least 1: GL's mip levels), each texel the
// FARTHEST depth of the 2x2 texels below it, and at an odd edge of the level below of
// its last row or column too, so a texel bounds every depth it covers: level-0 pixel p
// lies in level-l texel min(p >> l, last).
// A sphere is hidden when the nearest depth of its bounding box is behind the farthest
// depth of every texel its screen rectangle touches, at the level where that rectangle
// spans at most kPyramidTestSpan texels a side.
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

// Where a sphere falls on the screen: the rectangle of its projection (uv in [0, 1],
// (0, 0) the first pixel's corner) and its nearest window depth. `testable` is false
// when the sphere reaches nearer than the near plane (around or behind the eye):
// such a sphere is never culled.
struct SphereFootprint {
  vec2 uv_min{0.0f}, uv_max{0.0f};
  float nearest_depth = 0.0f;
  bool testable = false;
};

// The exact footprint under `view` and a symmetric perspective `projection`
// (Camera::projection(): GL's, looking down -z). On each screen axis the rectangle's
// edges are the projections of the two lines from the eye that touch the sphere in
// that axis's plane through the view direction; the nearest depth is its centre's
// view depth less its radius. (The box around the sphere, projected, is up to 1.7 times
// wider and reaches a radius nearer: it hides fewer clusters.)
inline SphereFootprint sphere_footprint(const mat4& view, const mat4& projection, const Sphere& sphere) {
  SphereFootprint f;
  const vec3 c = vec3(view * vec4(sphere.center, 1.0f));
  const float d = -c.z, r = sphere.radius;  // the centre's distance ahead of the eye
  const float z_near = projection[3][2] / (projection[2][2] - 1.0f);
  if (!(d - r > z_near)) return f;
  // tan of the two touching lines' angles from the view direction, in the plane of
  // one screen axis: the centre's direction turned by +-asin(r / |(x, d)|).
  const auto touching = [&](float x) {
    const float s = std::sqrt(x * x + d * d - r * r);
    return vec2((x * s - d * r) / (d * s + x * r), (x * s + d * r) / (d * s - x * r));
  };
  const vec2 tx = touching(c.x) * projection[0][0], ty = touching(c.y) * projection[1][1];
  f.uv_min = vec2(tx.x, ty.x) * 0.5f + 0.5f;
  f.uv_max = vec2(tx.y, ty.y) * 0.5f + 0.5f;
  const vec4 nearest = projection * vec4(0.0f, 0.0f, -(d - r), 1.0f);
  f.nearest_depth = nearest.z / nearest.w * 0.5f + 0.5f;
  f.testable = true;
  return f;
}

// The level and texel range a footprint is tested over in a pyramid of a `size`
// depth buffer: the lowest level at which the rectangle is at most
// kPyramidTestSpan texels wide and high, so that it touches at most
// (kPyramidTestSpan + 1)^2 texels.
inline constexpr int kPyramidTestSpan = 4;  // cull_spheres.comp's OCCLUSION_CULL_SPAN
struct PyramidRect {
  int level = 0;
  ivec2 first{0}, last{0};  // inclusive, clamped to the level
};

inline PyramidRect pyramid_rect(const SphereFootprint& f, ivec2 size, int levels) {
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

// True when the sphere is hidden: `farthest(level, texel)` reads the pyramid.
template <class Farthest>
bool sphere_occluded(const SphereFootprint& f, ivec2 size, int levels, Farthest&& farthest) {
  if (!f.testable || f.uv_max.x < 0.0f || f.uv_max.y < 0.0f || f.uv_min.x > 1.0f || f.uv_min.y > 1.0f)
    return false;  // off screen: the frustum's business, not the pyramid's
  const PyramidRect r = pyramid_rect(f, size, levels);
  float far_depth = 0.0f;
  for (int y = r.first.y; y <= r.last.y; ++y)
    for (int x = r.first.x; x <= r.last.x; ++x) far_depth = std::max(far_depth, farthest(r.level, ivec2(x, y)));
  return f.nearest_depth > far_depth;
}

}  // namespace ictinus::occlusion
