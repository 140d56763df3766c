// depth_pyramid.hpp, the CPU reference of the GL depth pyramid: its level sizes are
// GL's mip levels, a sphere's footprint is its projection and nearest depth, and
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

// The footprint is the projection's own rectangle and depth: every point of the sphere
// inside it and no nearer, and on each side a point of the sphere on the edge (a
// looser rectangle, such as the projected box around the sphere, fails that).
TEST(DepthPyramid, FootprintIsTheSpheresProjectionAndNearestDepth) {
  Camera turned = looking_down_minus_z();
  turned.eye = vec3(3.0f, 2.0f, 5.0f);
  turned.target = vec3(-4.0f, 1.0f, -6.0f);
  for (const Camera& c : {looking_down_minus_z(), turned}) {
    const mat4 vp = c.view_projection();
    for (const Sphere& s : {Sphere{vec3(1.0f, 0.5f, -10.0f), 0.8f}, Sphere{vec3(-6.0f, 3.0f, -7.0f), 2.5f},
                            Sphere{vec3(0.5f, -1.0f, -2.0f), 1.2f}}) {
      const SphereFootprint f = sphere_footprint(c.view(), c.projection(), s);
      ASSERT_TRUE(f.testable);
      vec2 lo(1e30f), hi(-1e30f);
      float nearest = 1.0f;
      for (int i = 0; i < 400; ++i)
        for (int j = 0; j <= 200; ++j) {
          const float a = 2.0f * float(M_PI) * float(i) / 400.0f, b = float(M_PI) * (float(j) / 200.0f - 0.5f);
          const vec3 p = s.center + s.radius * vec3(std::cos(a) * std::cos(b), std::sin(b), std::sin(a) * std::cos(b));
          const vec4 clip = vp * vec4(p, 1.0f);
          const vec3 ndc = vec3(clip) / clip.w;
          lo = glm::min(lo, vec2(ndc) * 0.5f + 0.5f);
          hi = glm::max(hi, vec2(ndc) * 0.5f + 0.5f);
          nearest = std::min(nearest, ndc.z * 0.5f + 0.5f);
        }
      // Inside (to float rounding) ...
      EXPECT_TRUE(glm::all(glm::greaterThanEqual(lo, f.uv_min - 1e-5f)));
      EXPECT_TRUE(glm::all(glm::lessThanEqual(hi, f.uv_max + 1e-5f)));
      EXPECT_LE(f.nearest_depth, nearest + 1e-6f);
      // ... and touching: the sampled sphere reaches each edge within a sample's spacing.
      const vec2 extent = f.uv_max - f.uv_min;
      EXPECT_LT(glm::length(lo - f.uv_min), 2e-3f * glm::length(extent)) << s.center.x;
      EXPECT_LT(glm::length(hi - f.uv_max), 2e-3f * glm::length(extent)) << s.center.x;
      EXPECT_NEAR(f.nearest_depth, nearest, 1e-5f);
    }
  }
  const Camera c = looking_down_minus_z();
  EXPECT_FALSE(sphere_footprint(c.view(), c.projection(), {vec3(0, 0, 0.5f), 1.0f}).testable) << "around the eye";
  EXPECT_FALSE(sphere_footprint(c.view(), c.projection(), {vec3(0, 0, 5.0f), 1.0f}).testable) << "behind the eye";
  EXPECT_FALSE(sphere_footprint(c.view(), c.projection(), {vec3(0, 0, -1.05f), 1.0f}).testable)
      << "through the near plane";
}

TEST(DepthPyramid, CullsExactlyWhatIsBehindTheFarthestDepthRead) {
  const Camera c = looking_down_minus_z();
  const ivec2 size(160, 90);
  const int levels = pyramid_levels(size);
  const Sphere sphere{vec3(0, 0, -20.0f), 1.0f};
  const SphereFootprint f = sphere_footprint(c.view(), c.projection(), sphere);
  const PyramidRect r = pyramid_rect(f, size, levels);
  // At the lowest level where the rectangle is at most kPyramidTestSpan texels a side.
  const vec2 pixels = (f.uv_max - f.uv_min) * vec2(size);
  EXPECT_LE(std::max(pixels.x, pixels.y), float(kPyramidTestSpan << r.level));
  EXPECT_GT(std::max(pixels.x, pixels.y), float(kPyramidTestSpan << r.level) / 2.0f);
  EXPECT_LE(r.last.x - r.first.x, kPyramidTestSpan);
  EXPECT_LE(r.last.y - r.first.y, kPyramidTestSpan);
  // A wall at the sphere's nearest depth hides nothing; a hair nearer, it hides the sphere.
  EXPECT_FALSE(sphere_occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth; }));
  EXPECT_TRUE(sphere_occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth - 1e-6f; }));
  // One texel of those read farther than the sphere (a gap in the wall): visible.
  EXPECT_FALSE(sphere_occluded(f, size, levels, [&](int, ivec2 t) { return t == r.last ? 1.0f : 0.0f; }));
  // Off screen and behind the eye: never culled.
  const SphereFootprint off = sphere_footprint(c.view(), c.projection(), {vec3(80.0f, 0, -20.0f), 1.0f});
  EXPECT_FALSE(sphere_occluded(off, size, levels, [](int, ivec2) { return 0.0f; }));
  const SphereFootprint behind = sphere_footprint(c.view(), c.projection(), {vec3(0, 0, 3.0f), 1.0f});
  EXPECT_FALSE(sphere_occluded(behind, size, levels, [](int, ivec2) { return 0.0f; }));
}

}  // namespace
