// depth_pyramid.hpp, the CPU reference of the GL depth pyramid: its level sizes are
// GL's mip levels, a sphere's footprint holds its projection and nearest depth, and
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

TEST(DepthPyramid, FootprintHoldsTheSpheresProjectionAndNearestDepth) {
  const Camera c = looking_down_minus_z();
  const mat4 vp = c.view_projection();
  const Sphere s{vec3(1.0f, 0.5f, -10.0f), 0.8f};
  const SphereFootprint f = sphere_footprint(vp, s);
  ASSERT_TRUE(f.testable);
  // Points of the sphere project inside the rectangle and no nearer than its depth.
  for (int k = 0; k < 64; ++k) {
    const float a = 0.7f * float(k), b = 0.3f * float(k);
    const vec3 p = s.center + s.radius * vec3(std::cos(a) * std::cos(b), std::sin(b), std::sin(a) * std::cos(b));
    const vec4 clip = vp * vec4(p, 1.0f);
    const vec3 ndc = vec3(clip) / clip.w;
    const vec2 uv = vec2(ndc) * 0.5f + 0.5f;
    EXPECT_TRUE(glm::all(glm::greaterThanEqual(uv, f.uv_min)) && glm::all(glm::lessThanEqual(uv, f.uv_max)));
    EXPECT_LE(f.nearest_depth, ndc.z * 0.5f + 0.5f);
  }
  EXPECT_FALSE(sphere_footprint(vp, {vec3(0, 0, 0.5f), 1.0f}).testable) << "around the eye";
  EXPECT_FALSE(sphere_footprint(vp, {vec3(0, 0, 5.0f), 1.0f}).testable) << "behind the eye";
}

TEST(DepthPyramid, CullsExactlyWhatIsBehindTheFarthestDepthRead) {
  const Camera c = looking_down_minus_z();
  const mat4 vp = c.view_projection();
  const ivec2 size(160, 90);
  const int levels = pyramid_levels(size);
  const Sphere sphere{vec3(0, 0, -20.0f), 1.0f};
  const SphereFootprint f = sphere_footprint(vp, sphere);
  const PyramidRect r = pyramid_rect(f, size, levels);
  EXPECT_LE(r.last.x - r.first.x, 1);
  EXPECT_LE(r.last.y - r.first.y, 1);
  // A wall at the sphere's nearest depth hides nothing; a hair nearer, it hides the sphere.
  EXPECT_FALSE(sphere_occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth; }));
  EXPECT_TRUE(sphere_occluded(f, size, levels, [&](int, ivec2) { return f.nearest_depth - 1e-6f; }));
  // One texel of those read farther than the sphere (a gap in the wall): visible.
  EXPECT_FALSE(sphere_occluded(f, size, levels, [&](int, ivec2 t) { return t == r.last ? 1.0f : 0.0f; }));
  // Off screen and behind the eye: never culled.
  const SphereFootprint off = sphere_footprint(vp, {vec3(80.0f, 0, -20.0f), 1.0f});
  EXPECT_FALSE(sphere_occluded(off, size, levels, [](int, ivec2) { return 0.0f; }));
  const SphereFootprint behind = sphere_footprint(vp, {vec3(0, 0, 3.0f), 1.0f});
  EXPECT_FALSE(sphere_occluded(behind, size, levels, [](int, ivec2) { return 0.0f; }));
}

}  // namespace
