// depth_pyramid.hpp, the CPU reference of the GL depth pyramid: its level sizes are
// GL's mip levels, a box's footprint is its projection and nearest depth, and
// the test culls exactly what lies behind the farthest depth it reads.
#include <ictinus/occlusion/depth_pyramid.hpp>

#include <ictinus/core/camera.hpp>

#include <gtest/gtest.h>

using namespace ictinus;
using namespace ictinus::occlusion;

namespace {

Camera looking_down_minus_z() {
  Camera c;
  c.eye = vec3(0);
  c.target = vec3(0, 0, -1);
  c.fov_y = glm::radians(60.0f);
  c.aspect = 16.0f / 9.0f;
  c.z_near = 0.1f;
  c.z_far = 100.0f;
  return c;
}

TEST(DepthPyramid, LevelsAreGlsMipLevels) {
  EXPECT_EQ(pyramid_levels({1, 1}), 1);
  EXPECT_EQ(pyramid_levels({160, 90}), 8);  // 160 80 40 20 10 5 2 1
  EXPECT_EQ(pyramid_levels({203, 117}), 8);
  EXPECT_EQ(pyramid_level_size({203, 117}, 1), ivec2(101, 58));
  EXPECT_EQ(pyramid_level_size({203, 117}, 7), ivec2(1, 1));
  EXPECT_EQ(pyramid_level_size({1920, 1080}, 10), ivec2(1, 1));
  EXPECT_EQ(pyramid_levels({1920, 1080}), 11);
}

// The footprint is the projection's own rectangle and depth: every point of the box
// inside it and no nearer, and a corner on each edge and at the nearest depth.
TEST(DepthPyramid, FootprintIsTheBoxsProjectionAndNearestDepth) {
  Camera turned = looking_down_minus_z();
  turned.eye = vec3(3.0f, 2.0f, 5.0f);
  turned.target = vec3(-4.0f, 1.0f, -6.0f);
  for (const Camera& c : {looking_down_minus_z(), turned}) {
    const mat4 vp = c.view_projection();
    for (const Aabb& box : {Aabb{vec3(0.5f, 0.0f, -11.0f), vec3(1.5f, 1.0f, -9.0f)},
                            Aabb{vec3(-8.0f, 1.0f, -9.0f), vec3(-4.0f, 5.0f, -5.0f)},
                            Aabb{vec3(-0.5f, -2.0f, -3.0f), vec3(1.5f, 0.0f, -1.0f)}}) {
      const Footprint f = box_footprint(vp, box);
      ASSERT_TRUE(f.testable);
      vec2 lo(1e30f), hi(-1e30f);
      float nearest = 1.0f;
      for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 10; ++j)
          for (int k = 0; k <= 10; ++k) {
            const vec3 p = glm::mix(box.min, box.max, vec3(float(i), float(j), float(k)) / 10.0f);
            const vec4 clip = vp * vec4(p, 1.0f);
            const vec3 ndc = vec3(clip) / clip.w;
            lo = glm::min(lo, vec2(ndc) * 0.5f + 0.5f);
            hi = glm::max(hi, vec2(ndc) * 0.5f + 0.5f);
            nearest = std::min(nearest, ndc.z * 0.5f + 0.5f);
          }
      EXPECT_TRUE(glm::all(glm::lessThan(glm::abs(lo - f.uv_min), vec2(1e-6f))));
      EXPECT_TRUE(glm::all(glm::lessThan(glm::abs(hi - f.uv_max), vec2(1e-6f))));
      EXPECT_NEAR(f.nearest_depth, nearest, 1e-7f);
    }
  }
  const mat4 vp = looking_down_minus_z().view_projection();
  EXPECT_FALSE(box_footprint(vp, {vec3(-1, -1, -1), vec3(1, 1, 1)}).testable) << "around the eye";
  EXPECT_FALSE(box_footprint(vp, {vec3(-1, -1, 4), vec3(1, 1, 6)}).testable) << "behind the eye";
}

TEST(DepthPyramid, CullsExactlyWhatIsBehindTheFarthestDepthRead) {
  const Camera c = looking_down_minus_z();
  const mat4 vp = c.view_projection();
  const ivec2 size(160, 90);
  const int levels = pyramid_levels(size);
  const Aabb box{vec3(-1, -1, -21.0f), vec3(1, 1, -19.0f)};
  const Footprint f = box_footprint(vp, box);
  const PyramidRect r = pyramid_rect(f, size, levels);
  // At the lowest level where the rectangle is at most kPyramidTestSpan texels a side.
  const vec2 pixels = (f.uv_max - f.uv_min) * vec2(size);
  EXPECT_LE(std::max(pixels.x, pixels.y), float(kPyramidTestSpan << r.level));
  EXPECT_GT(std::max(pixels.x, pixels.y), float(kPyramidTestSpan << r.level) / 2.0f);
  EXPECT_LE(r.last.x - r.first.x, kPyramidTestSpan);
  EXPECT_LE(r.last.y - r.first.y, kPyramidTestSpan);
  // A wall at the box's nearest depth hides nothing; a hair nearer, it hides the box.
  EXPECT_FALSE(occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth; }));
  EXPECT_TRUE(occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth - 1e-6f; }));
  // One texel of those read farther than the box (a gap in the wall): visible.
  EXPECT_FALSE(occluded(f, size, levels, [&](int, ivec2 t) { return t == r.last ? 1.0f : 0.0f; }));
  // Off screen and behind the eye: never culled.
  const Footprint off = box_footprint(vp, {vec3(79, -1, -21), vec3(81, 1, -19)});
  EXPECT_FALSE(occluded(off, size, levels, [](int, ivec2) { return 0.0f; }));
  const Footprint behind = box_footprint(vp, {vec3(-1, -1, 2), vec3(1, 1, 4)});
  EXPECT_FALSE(occluded(behind, size, levels, [](int, ivec2) { return 0.0f; }));
}

}  // namespace
