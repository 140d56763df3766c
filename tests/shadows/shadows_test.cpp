// The shadows runtime (GL-free): the stabilised light fit, the PCF kernels and
// bias, and the reprojection cache's math, against analytic answers.
#include <ictinus/shadows/light_fit.hpp>
#include <ictinus/shadows/pcf.hpp>
#include <ictinus/shadows/reprojection.hpp>

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <vector>

using namespace ictinus;
using namespace ictinus::shadows;

namespace {

Camera test_camera(const vec3& eye, const vec3& target) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.fov_y = glm::radians(50.0f);
  c.aspect = 16.0f / 9.0f;
  c.z_near = 0.1f;
  c.z_far = 100.0f;
  return c;
}

// The eight corners of the view slice between view depths n and f.
std::array<vec3, 8> slice_corners(const Camera& c, float n, float f) {
  const vec3 fwd = c.forward(), right = glm::normalize(glm::cross(fwd, c.up)), up = glm::cross(right, fwd);
  const float ty = std::tan(0.5f * c.fov_y), tx = ty * c.aspect;
  std::array<vec3, 8> out;
  int k = 0;
  for (float d : {n, f})
    for (float sx : {-1.0f, 1.0f})
      for (float sy : {-1.0f, 1.0f}) out[k++] = c.eye + fwd * d + right * (sx * tx * d) + up * (sy * ty * d);
  return out;
}

float fraction(float v) { return std::abs(v - std::round(v)); }

TEST(ShadowsSunDirection, ZenithHorizonAndCompass) {
  const vec3 zenith = sun_direction(90.0f, 0.0f);
  EXPECT_NEAR(zenith.y, 1.0f, 1e-6f);
  const vec3 north = sun_direction(0.0f, 0.0f), east = sun_direction(0.0f, 90.0f);
  EXPECT_NEAR(north.z, -1.0f, 1e-6f);
  EXPECT_NEAR(east.x, 1.0f, 1e-6f);
  const vec3 s = sun_direction(30.0f, 200.0f);
  EXPECT_NEAR(glm::length(s), 1.0f, 1e-6f);
  EXPECT_NEAR(std::asin(s.y), glm::radians(30.0f), 1e-5f);
}

TEST(ShadowsLightFit, SliceAndCastersAreInsideTheLightVolume) {
  const Camera c = test_camera({3, 2, 8}, {0, 0, 0});
  const vec3 to_sun = sun_direction(35.0f, 120.0f);
  Aabb casters;  // a tall tower outside the slice, towards the sun
  casters.expand(vec3(0, 0, 0));
  casters.expand(to_sun * 30.0f + vec3(1, 0, 1));
  auto fit = fit_sun_to_view(c, 0.5f, 20.0f, to_sun, casters, {.resolution = 1024});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  for (const vec3& p : slice_corners(c, 0.5f, 20.0f)) {
    const vec4 clip = fit->view_projection * vec4(p, 1.0f);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_GE(clip[axis], -1.0f) << "axis " << axis;
      EXPECT_LE(clip[axis], 1.0f) << "axis " << axis;
    }
  }
  for (int k = 0; k < 8; ++k) {
    const vec3 corner = glm::mix(casters.min, casters.max, vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
    EXPECT_GE((fit->view_projection * vec4(corner, 1.0f)).z, -1.0f) << "caster corner " << k << " clipped by near";
  }
  // Depth grows away from the sun.
  EXPECT_LT(shadow_map_coordinates(*fit, to_sun * 2.0f).z, shadow_map_coordinates(*fit, vec3(0)).z);
  EXPECT_NEAR(fit->texel_world, 2.0f * fit->radius / 1024.0f, 1e-6f);
}

TEST(ShadowsLightFit, SliceSphereTouchesItsFarthestCornersWhateverTheOrientation) {
  const Camera a = test_camera({0, 0, 0}, {0, 0, -1});
  const Camera b = test_camera({5, -3, 2}, {7, 1, -4});
  const Sphere sa = frustum_slice_sphere(a, 1.0f, 30.0f), sb = frustum_slice_sphere(b, 1.0f, 30.0f);
  EXPECT_FLOAT_EQ(sa.radius, sb.radius);
  float farthest = 0.0f;
  for (const vec3& p : slice_corners(a, 1.0f, 30.0f)) farthest = std::max(farthest, glm::distance(p, sa.center));
  EXPECT_NEAR(farthest, sa.radius, 1e-3f * sa.radius) << "the sphere touches the farthest corners";
}

// The test the design asks for: a sub-texel camera translation moves the map's
// texel grid over the world by whole texels only. Without snapping it would move
// by the fraction (the shimmer), which the control checks.
TEST(ShadowsLightFit, SubTexelCameraMotionMovesTheGridByWholeTexels) {
  const vec3 to_sun = sun_direction(40.0f, 30.0f);
  Camera c = test_camera({1, 1.7f, 4}, {0, 0.5f, 0});
  auto first = fit_sun_to_view(c, 0.2f, 12.0f, to_sun, {}, {.resolution = 2048});
  ASSERT_TRUE(first.ok());
  const float texel = first->texel_world;
  const std::array<vec3, 3> probes{vec3(0, 0, 0), vec3(0.37f, 0.1f, -0.8f), vec3(-2, 0.3f, 1.5f)};
  int fractional_without_snap = 0;
  for (int step = 1; step <= 20; ++step) {
    const vec3 move = vec3(0.13f, 0.05f, -0.21f) * (texel * 0.37f * float(step));
    Camera moved = c;
    moved.eye += move;
    moved.target += move;
    auto snapped = fit_sun_to_view(moved, 0.2f, 12.0f, to_sun, {}, {.resolution = 2048});
    auto free = fit_sun_to_view(moved, 0.2f, 12.0f, to_sun, {}, {.resolution = 2048, .snap = false});
    ASSERT_TRUE(snapped.ok() && free.ok());
    EXPECT_FLOAT_EQ(snapped->texel_world, texel) << "the texel size must not change";
    for (const vec3& p : probes) {
      const vec3 a = shadow_map_coordinates(*first, p), b = shadow_map_coordinates(*snapped, p);
      EXPECT_LT(fraction(a.x - b.x), 2e-3f) << "step " << step;
      EXPECT_LT(fraction(a.y - b.y), 2e-3f) << "step " << step;
      const vec3 f = shadow_map_coordinates(*free, p);
      fractional_without_snap += fraction(a.x - f.x) > 0.05f || fraction(a.y - f.y) > 0.05f;
    }
  }
  EXPECT_GT(fractional_without_snap, 20) << "without snapping the grid should slide by fractions";
}

TEST(ShadowsLightFit, BoundsFitHoldsTheBox) {
  Aabb box;
  box.expand(vec3(-5, 0, -3));
  box.expand(vec3(4, 6, 2));
  auto fit = fit_sun_to_bounds(box, sun_direction(90.0f, 0.0f), {.resolution = 512});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  for (int k = 0; k < 8; ++k) {
    const vec3 corner = glm::mix(box.min, box.max, vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
    const vec3 m = shadow_map_coordinates(*fit, corner);
    EXPECT_GE(m.x, 0.0f);
    EXPECT_LE(m.x, 512.0f);
    EXPECT_GE(m.z, 0.0f);
    EXPECT_LE(m.z, 1.0f);
  }
  // Sun at the zenith: the top of the box is nearer the light than its bottom.
  EXPECT_LT(shadow_map_coordinates(*fit, vec3(0, 6, 0)).z, shadow_map_coordinates(*fit, vec3(0, 0, 0)).z);
}

// A map drawn for one sun serves a sun turned by up to texel_angle: any shadow it
// casts lands within a texel of where the new sun puts it. For caster points c in
// the sphere and the receivers r = c - t * to_sun_new along the new sun (t up to
// the sphere's diameter), the old map sees c and r less than a texel apart.
TEST(ShadowsLightFit, AMapServesASunTurnedByATexelsAngle) {
  Aabb box;
  box.expand(vec3(-60, 0, -40));
  box.expand(vec3(70, 25, 35));
  const vec3 sun = sun_direction(40.0f, 200.0f);
  auto drawn = fit_sun_to_bounds(box, sun, {.resolution = 2048});
  ASSERT_TRUE(drawn.ok());
  const float angle = texel_angle(*drawn);
  EXPECT_NEAR(angle, drawn->texel_world / (2.0f * drawn->radius), 1e-9f);
  // Turn the sun about an axis across it by 0.99 and 1.5 texel angles.
  const vec3 axis = glm::normalize(glm::cross(sun, vec3(0, 1, 0)));
  auto turned = [&](float by) { return vec3(glm::rotate(mat4(1.0f), by * angle, axis) * vec4(sun, 0.0f)); };
  auto near_sun = fit_sun_to_bounds(box, turned(0.99f), {.resolution = 2048});
  auto far_sun = fit_sun_to_bounds(box, turned(1.5f), {.resolution = 2048});
  ASSERT_TRUE(near_sun.ok() && far_sun.ok());
  EXPECT_TRUE(map_still_serves(*drawn, *drawn));
  EXPECT_TRUE(map_still_serves(*drawn, *near_sun));
  EXPECT_FALSE(map_still_serves(*drawn, *far_sun));
  float worst = 0.0f;
  for (int k = 0; k < 512; ++k) {
    const auto n = std::uint32_t(3 * k);
    const vec3 u(unit_float(hash32(n)), unit_float(hash32(n + 1)), unit_float(hash32(n + 2)));
    const vec3 c = drawn->sphere_center + (u * 2.0f - 1.0f) * (drawn->radius / std::sqrt(3.0f));
    for (const float t : {0.5f, 1.0f, 2.0f}) {
      const vec3 r = c - t * drawn->radius * near_sun->to_sun;
      const vec3 a = shadow_map_coordinates(*drawn, c), b = shadow_map_coordinates(*drawn, r);
      worst = std::max(worst, glm::length(vec2(a) - vec2(b)));
    }
  }
  EXPECT_LT(worst, 1.0f) << "texels between a caster and its new shadow in the old map";
  // Another sphere, or resolution: never.
  Aabb other = box;
  other.expand(vec3(0, 40, 0));
  EXPECT_FALSE(map_still_serves(*drawn, *fit_sun_to_bounds(other, sun, {.resolution = 2048})));
  EXPECT_FALSE(map_still_serves(*drawn, *fit_sun_to_bounds(box, sun, {.resolution = 1024})));
}

TEST(ShadowsLightFit, BadInputIsOneClearError) {
  const Camera c = test_camera({0, 1, 3}, {0, 0, 0});
  auto bad_sun = fit_sun_to_view(c, 0.1f, 10.0f, vec3(0, 2, 0));
  ASSERT_FALSE(bad_sun.ok());
  EXPECT_NE(bad_sun.error().message.find("sun direction"), std::string::npos);
  auto bad_res = fit_sun_to_view(c, 0.1f, 10.0f, vec3(0, 1, 0), {}, {.resolution = 3});
  ASSERT_FALSE(bad_res.ok());
  EXPECT_NE(bad_res.error().message.find("resolution 3"), std::string::npos);
  auto bad_slice = fit_sun_to_view(c, 5.0f, 1.0f, vec3(0, 1, 0));
  ASSERT_FALSE(bad_slice.ok());
  EXPECT_NE(bad_slice.error().message.find("view slice"), std::string::npos);
  auto nan_sun = fit_sun_to_bounds(Aabb{vec3(0), vec3(1)}, vec3(std::nanf(""), 1, 0));
  EXPECT_FALSE(nan_sun.ok());
  auto empty = fit_sun_to_bounds(Aabb{}, vec3(0, 1, 0));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("scene bounds"), std::string::npos);
}

TEST(ShadowsPoissonDisk, DeterministicInsideTheDiskAndWellSpaced) {
  EXPECT_TRUE(poisson_disk(2).empty());
  EXPECT_TRUE(poisson_disk(0).empty());
  ASSERT_EQ(poisson_disk(1).size(), 1u);
  EXPECT_EQ(poisson_disk(1)[0], vec2(0.0f));
  for (int n : {4, 16}) {
    const auto disk = poisson_disk(n);
    ASSERT_EQ(disk.size(), std::size_t(n));
    // Rebuilt from scratch with the same seed: the same taps (no hidden state).
    std::vector<vec2> again;
    if (n == 4) {
      const auto rebuilt = detail::dart_throw<4>(4);
      again.assign(rebuilt.taps.begin(), rebuilt.taps.end());
    } else {
      const auto rebuilt = detail::interleaved_16();
      again.assign(rebuilt.taps.begin(), rebuilt.taps.end());
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_LE(glm::length(disk[i]), 1.0f);
      EXPECT_EQ(disk[i], again[i]);
    }
    // Independent brute-force minimum distance against the packing bound.
    float min_d = 10.0f;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) min_d = std::min(min_d, glm::distance(disk[i], disk[j]));
    const float hex = std::sqrt(2.0f * kPi / (std::sqrt(3.0f) * float(n)));
    EXPECT_GE(min_d, 0.5f * hex) << n << " taps: clumped";
    EXPECT_FLOAT_EQ(poisson_min_distance(n), min_d);
  }
}

TEST(ShadowsPoissonDisk, AmortizedSubsetsEachSpanTheDisk) {
  const auto disk = poisson_disk(16);
  for (int s = 0; s < kAmortizedSubsets; ++s) {
    vec2 centroid(0.0f);
    int quadrants = 0;
    for (int i = 0; i < kAmortizedTaps; ++i) {
      const vec2 t = disk[s * kAmortizedTaps + i];
      centroid += t / float(kAmortizedTaps);
      quadrants |= 1 << ((t.x >= 0 ? 1 : 0) + (t.y >= 0 ? 2 : 0));
    }
    EXPECT_LT(glm::length(centroid), 0.4f) << "subset " << s << " leans to one side";
    EXPECT_GE(std::popcount(unsigned(quadrants)), 3) << "subset " << s;
  }
}

TEST(ShadowsRotationNoise, UnitVectorsUniformInAngle) {
  std::vector<vec2> noise(1024);
  rotation_noise(noise, 7);
  std::array<int, 8> octants{};
  for (const vec2& r : noise) {
    EXPECT_NEAR(glm::length(r), 1.0f, 1e-5f);
    const float a = std::atan2(r.y, r.x) + kPi;
    octants[std::min(7, int(a / (2.0f * kPi) * 8.0f))]++;
  }
  for (int count : octants) EXPECT_NEAR(count, 128, 40);  // ~3.5 sigma of a binomial(1024, 1/8)
  std::vector<vec2> same(1024);
  rotation_noise(same, 7);
  EXPECT_EQ(noise, same);
}

TEST(ShadowsReceiverPlane, GradientIsThePlaneDepthAndBiasGrowsWithSlope) {
  const DepthBias bias;
  // Facing the light: no slope, the constant bias only.
  const ReceiverPlane flat = receiver_plane(bias, vec3(0, 0, 1), 0.01f, 10.0f);
  EXPECT_EQ(flat.gradient, vec2(0.0f));
  EXPECT_FLOAT_EQ(flat.bias, bias.constant_texels * 0.01f / 10.0f);
  // A plane tilted by 60 degrees about light-space y: depth (-z) grows by tan(60) per unit of x.
  const float t = glm::radians(60.0f);
  const vec3 n(std::sin(t), 0.0f, std::cos(t));
  const ReceiverPlane tilted = receiver_plane(bias, n, 0.01f, 10.0f);
  // Walk one texel along x on the plane n.(q - 0) = 0 and measure its depth directly.
  const vec3 q(0.01f, 0.0f, -(n.x * 0.01f) / n.z);
  EXPECT_NEAR(tilted.gradient.x, -q.z / 10.0f, 1e-7f);
  EXPECT_NEAR(tilted.gradient.y, 0.0f, 1e-9f);
  EXPECT_GT(tilted.bias, flat.bias);
  // Grazing: the slope clamps.
  const ReceiverPlane grazing = receiver_plane(bias, glm::normalize(vec3(1, 0, 1e-5f)), 0.01f, 10.0f);
  EXPECT_NEAR(glm::length(grazing.gradient), bias.max_slope * 0.01f / 10.0f, 1e-6f);
}

TEST(ShadowsReprojection, SameCameraSamePixelOffScreenAndBehind) {
  const Camera c = test_camera({0, 1, 5}, {0, 0, 0});
  const mat4 vp = c.view_projection(), inv = glm::inverse(vp);
  const ivec2 size(320, 180);
  for (const vec2 pixel : {vec2(10.5f, 20.5f), vec2(160.5f, 90.5f), vec2(319.5f, 179.5f)}) {
    const vec2 uv = pixel / vec2(size);
    const vec3 w = world_from_depth(inv, uv, 0.97f);
    const Reprojected r = reproject(vp, w);
    ASSERT_TRUE(r.on_screen);
    // The footprint sits on the pixel itself: texel position = its index.
    const HistoryFootprint f = history_footprint(r.uv, size);
    EXPECT_NEAR(float(f.base.x) + f.fraction.x, pixel.x - 0.5f, 1e-3f);
    EXPECT_NEAR(float(f.base.y) + f.fraction.y, pixel.y - 0.5f, 1e-3f);
    // Clip w is the distance along the view axis.
    EXPECT_NEAR(r.view_depth, glm::dot(w - c.eye, c.forward()), 1e-3f * r.view_depth);
  }
  EXPECT_FALSE(reproject(vp, vec3(0, 1, 10)).on_screen) << "behind the camera";
  EXPECT_FALSE(reproject(vp, vec3(50, 0, 0)).on_screen) << "far to the side";
}

TEST(ShadowsReprojection, MovedCameraFindsThePointWhereItWas) {
  const Camera previous = test_camera({0, 1, 5}, {0, 0, 0});
  const Camera current = test_camera({0.4f, 1.1f, 4.7f}, {0.1f, 0, 0});
  const vec3 point(0.3f, 0.2f, -0.4f);
  // Where the previous camera saw it, independently: its own projection.
  const vec4 clip = previous.view_projection() * vec4(point, 1.0f);
  const vec2 expected = vec2(clip) / clip.w * 0.5f + 0.5f;
  const vec4 now = current.view_projection() * vec4(point, 1.0f);
  const vec3 w = world_from_depth(glm::inverse(current.view_projection()), vec2(now) / now.w * 0.5f + 0.5f,
                                  now.z / now.w * 0.5f + 0.5f);
  const Reprojected r = reproject(previous.view_projection(), w);
  EXPECT_NEAR(r.uv.x, expected.x, 1e-4f);
  EXPECT_NEAR(r.uv.y, expected.y, 1e-4f);
}

TEST(ShadowsReprojection, DepthMismatchRejects) {
  EXPECT_TRUE(history_matches(10.0f, 10.05f, 0.01f));
  EXPECT_FALSE(history_matches(10.0f, 10.2f, 0.01f)) << "another surface 20 cm behind";
  EXPECT_FALSE(history_matches(0.0f, 0.0f, 0.01f)) << "no history";
  EXPECT_FALSE(history_matches(-1.0f, 5.0f, 0.5f));
  EXPECT_FALSE(history_matches(5.0f, 0.0f, 0.5f)) << "a plane the ray does not meet";
}

TEST(ShadowsReprojection, FootprintWeighsTheFourNearestPixels) {
  const ivec2 size(320, 180);
  // At a pixel's centre: that pixel alone.
  const HistoryFootprint centre = history_footprint((vec2(10, 20) + 0.5f) / vec2(size), size);
  EXPECT_EQ(footprint_pixel(centre, 0, 0, size), ivec2(10, 20));
  EXPECT_NEAR(footprint_weight(centre, 0, 0), 1.0f, 1e-4f);
  // At the corner four pixels share: a quarter each.
  const HistoryFootprint corner = history_footprint(vec2(11, 21) / vec2(size), size);
  float sum = 0.0f;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(footprint_pixel(corner, i, j, size), ivec2(10 + i, 20 + j));
      EXPECT_NEAR(footprint_weight(corner, i, j), 0.25f, 1e-4f);
      sum += footprint_weight(corner, i, j);
    }
  EXPECT_NEAR(sum, 1.0f, 1e-6f);
  // At the image's edge the outside pixels are clamped in.
  const HistoryFootprint edge = history_footprint(vec2(0.1f / 320.0f, 0.5f), size);
  EXPECT_EQ(footprint_pixel(edge, 0, 0, size).x, 0);
}

// The plane test against the analytic floor y = 0 seen at a grazing angle, where one
// pixel's step in depth is more than the tolerance, and against a wall standing on
// it (the other side of a crease) at nearly the same depth.
TEST(ShadowsReprojection, PlaneDepthKeepsAGrazingFloorAndRejectsTheOtherSideOfACrease) {
  const Camera c = test_camera({0, 0.3f, 0}, {0, 0, -20});
  const mat4 vp = c.view_projection();
  const PreviousCamera previous = previous_camera(vp);
  EXPECT_NEAR(glm::distance(previous.eye, c.eye), 0.0f, 1e-4f);
  const ivec2 size(320, 180);
  const vec3 up(0, 1, 0);
  // Independently: where the ray from the eye through a pixel's centre meets y = 0.
  auto floor_under = [&](ivec2 pixel) {
    const vec2 ndc = (vec2(pixel) + 0.5f) / vec2(size) * 2.0f - 1.0f;
    const vec4 far = glm::inverse(vp) * vec4(ndc, 1.0f, 1.0f);
    const vec3 ray = vec3(far) / far.w - c.eye;
    return c.eye + ray * (-c.eye.y / ray.y);
  };
  auto uv_of = [&](ivec2 pixel) { return (vec2(pixel) + 0.5f) / vec2(size); };
  const ivec2 pixel(160, 84), below_pixel = pixel - ivec2(0, 1);
  const vec3 point = floor_under(pixel), below = floor_under(below_pixel);
  const float depth_here = (vp * vec4(point, 1.0f)).w, depth_below = (vp * vec4(below, 1.0f)).w;
  ASSERT_GT(std::abs(depth_below - depth_here), 0.01f * depth_here) << "the floor should be grazing here";
  const float expected = plane_view_depth(previous, uv_of(below_pixel), point, up);
  EXPECT_NEAR(expected, depth_below, 1e-3f * depth_below);
  EXPECT_TRUE(history_matches(depth_below, expected, 0.01f));
  EXPECT_FALSE(history_matches(depth_below, depth_here, 0.01f)) << "what comparing with the point's own depth did";
  // A wall through the point facing the camera (+z), on the floor: the floor's
  // depth under the pixel below is not on the wall's plane, though the two meet
  // at the point.
  const float on_wall = plane_view_depth(previous, uv_of(below_pixel), point, vec3(0, 0, 1));
  EXPECT_NEAR(on_wall, depth_here, 1e-3f * depth_here);
  EXPECT_FALSE(history_matches(depth_below, on_wall, 0.01f));
  // A plane seen edge-on, or met behind the eye: no depth.
  EXPECT_EQ(plane_view_depth(previous, uv_of(pixel), c.eye + vec3(0, 0, -1), vec3(1, 0, 0)), 0.0f);
  EXPECT_EQ(plane_view_depth(previous, uv_of(pixel), c.eye + vec3(0, 0, 1), vec3(0, 0, 1)), 0.0f);
}

TEST(ShadowsReprojection, GatherKeepsEachSubsetWhereItIsKnown) {
  SubsetGather g;
  g.add(vec4(0.2f, 1.0f, kUnknownSubset, kUnknownSubset), 0.5f);
  g.add(vec4(0.6f, 0.0f, 0.5f, kUnknownSubset), 0.3f);
  g.add(vec4(kUnknownSubset), 0.2f);
  const vec4 r = g.result();
  EXPECT_NEAR(r[0], (0.5f * 0.2f + 0.3f * 0.6f) / 0.8f, 1e-6f);
  EXPECT_NEAR(r[1], (0.5f * 1.0f + 0.3f * 0.0f) / 0.8f, 1e-6f);
  EXPECT_NEAR(r[2], 0.5f, 1e-6f) << "known over 0.3 of the footprint: enough";
  EXPECT_EQ(r[3], kUnknownSubset);
  SubsetGather thin;
  thin.add(vec4(0.5f), 0.2f);
  EXPECT_EQ(thin.result(), vec4(kUnknownSubset)) << "known over too little of the footprint";
}

TEST(ShadowsReprojection, AStillPixelHoldsTheSixteenTapMeanFromItsFourthFrame) {
  // Four subset results taken in turn at a pixel that does not move: from the fourth
  // frame on, exactly their mean (what the 16-tap filter gives).
  const std::array<float, 4> subsets{0.25f, 1.0f, 0.5f, 0.0f};
  const float mean = (0.25f + 1.0f + 0.5f + 0.0f) / 4.0f;
  vec4 cache(kUnknownSubset);
  for (int frame = 0; frame < 12; ++frame) {
    const int k = frame % 4;
    const SubsetMean m = combine_subsets(cache, k, subsets[k]);
    cache = refresh_subset(cache, k, subsets[k]);
    EXPECT_EQ(m.known, std::min(frame + 1, 4));
    if (frame >= 3) EXPECT_NEAR(m.value, mean, 1e-6f) << "frame " << frame;
  }
  // No history: the new value alone.
  const SubsetMean first = combine_subsets(vec4(kUnknownSubset), 2, 0.9f);
  EXPECT_EQ(first.value, 0.9f);
  EXPECT_EQ(first.known, 1);
}

// A shadow edge narrower than a pixel, seen by a moving camera: every subset is the
// same step, and resampling the history has blurred all of them alike. The fresh
// subset puts the edge back: the result is this frame's value, not the blur.
TEST(ShadowsReprojection, ACorrectionByTheFreshSubsetUndoesTheHistorysBlur) {
  const float blurred = 0.5f;  // every old subset, resampled across the edge
  for (const float fresh : {0.0f, 1.0f}) {
    const SubsetMean m = combine_subsets(vec4(blurred), 1, fresh);
    EXPECT_NEAR(m.value, fresh, 1e-6f);
    EXPECT_EQ(m.known, 4);
  }
  // Subsets that differ (a wide penumbra) keep their differences: the old mean plus
  // the change of the fresh one, clamped to a factor.
  EXPECT_NEAR(combine_subsets(vec4(0.2f, 0.4f, 0.6f, 0.8f), 0, 0.3f).value, 0.5f + 0.1f, 1e-6f);
  EXPECT_EQ(combine_subsets(vec4(0.9f, 1.0f, 1.0f, 0.2f), 3, 1.0f).value, 1.0f);
}

}  // namespace
