// Properties of the header-only core: frustum culling against projected samples,
// camera framing against the projected sphere, controllers against the camera
// they were built from, strided views against the structs they view, the LOD
// bands' screen bound against projected edges.
#include <ictinus/core/bounds.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/frame.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/core/strided_view.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace ictinus {
namespace {

// Clip-space test of a world point: the ground truth the frustum planes approximate.
bool projects_inside(const mat4& view_projection, const vec3& p) {
  const vec4 clip = view_projection * vec4(p, 1.0f);
  return clip.w > 0.0f && std::abs(clip.x) <= clip.w && std::abs(clip.y) <= clip.w && std::abs(clip.z) <= clip.w;
}

vec3 random_point(std::mt19937& rng, float extent) {
  std::uniform_real_distribution<float> d(-extent, extent);
  return {d(rng), d(rng), d(rng)};
}

// Evenly spread directions (Fibonacci sphere), for sampling a sphere's surface.
std::vector<vec3> sphere_directions(int count) {
  std::vector<vec3> directions;
  const float golden = kPi * (3.0f - std::sqrt(5.0f));
  for (int i = 0; i < count; ++i) {
    const float y = 1.0f - 2.0f * (i + 0.5f) / count;
    const float r = std::sqrt(1.0f - y * y);
    directions.emplace_back(r * std::cos(golden * i), y, r * std::sin(golden * i));
  }
  return directions;
}

Camera test_camera() {
  Camera c;
  c.eye = {1.0f, 2.0f, 5.0f};
  c.target = {0.0f, 0.5f, 0.0f};
  c.z_near = 0.1f;
  c.z_far = 50.0f;
  return c;
}

TEST(Camera, LookingStraightAlongUpStillSeesTheTarget) {
  // Straight down onto the target and straight up at it: the up vector is parallel
  // to the view, where a plain look-at gives NaN (a blank frame).
  for (const vec3 eye : {vec3(0, 3, 0), vec3(0, -3, 0)}) {
    Camera c;
    c.eye = eye;
    c.target = {0.0f, 0.0f, 0.0f};
    const mat4 view = c.view();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) ASSERT_TRUE(std::isfinite(view[i][j])) << "eye y " << eye.y;
    // The target lies on the view axis, in front of the eye, inside the frustum.
    const vec4 t = view * vec4(c.target, 1.0f);
    EXPECT_NEAR(t.x, 0.0f, 1e-5f);
    EXPECT_NEAR(t.y, 0.0f, 1e-5f);
    EXPECT_NEAR(t.z, -3.0f, 1e-5f);
    for (const Plane& p : c.frustum().planes) EXPECT_GT(p.signed_distance(c.target), 0.0f);
  }
  // A view across up keeps up exactly: every other camera's image is unchanged.
  const Camera c = test_camera();
  EXPECT_EQ(c.view_up(), c.up);
}

TEST(Frustum, PlanesAreUnitAndInwardFacing) {
  const Camera c = test_camera();
  const Frustum f = c.frustum();
  for (const Plane& p : f.planes) {
    EXPECT_NEAR(glm::length(p.normal), 1.0f, 1e-5f);
    EXPECT_GT(p.signed_distance(c.target), 0.0f);  // the target is inside every half-space
  }
}

TEST(Frustum, ClassifiesSpheresAroundTheCamera) {
  const Camera c = test_camera();
  const Frustum f = c.frustum();
  EXPECT_EQ(f.classify(Sphere{c.target, 0.01f}), Containment::kInside);
  // Entirely behind the eye.
  EXPECT_EQ(f.classify(Sphere{c.eye - 3.0f * c.forward(), 1.0f}), Containment::kOutside);
  // Centred on the near plane.
  EXPECT_EQ(f.classify(Sphere{c.eye + c.z_near * c.forward(), 0.05f}), Containment::kIntersects);
  // Beyond the far plane.
  EXPECT_EQ(f.classify(Sphere{c.eye + (c.z_far + 2.0f) * c.forward(), 1.0f}), Containment::kOutside);
}

TEST(Frustum, BoxContainingTheEyeIntersects) {
  const Camera c = test_camera();
  Aabb box;
  box.expand(c.eye - vec3(0.5f));
  box.expand(c.eye + vec3(0.5f));
  EXPECT_EQ(c.frustum().classify(box), Containment::kIntersects);
}

TEST(Frustum, AabbClassifyIsConservativeAgainstSampledPoints) {
  const Camera c = test_camera();
  const mat4 vp = c.view_projection();
  const Frustum f = c.frustum();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> size(0.01f, 3.0f), unit(0.0f, 1.0f);
  int checked_outside = 0, checked_inside = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Aabb box;
    const vec3 corner = random_point(rng, 8.0f);
    box.expand(corner);
    box.expand(corner + vec3(size(rng), size(rng), size(rng)));
    const Containment result = f.classify(box);
    bool any_inside = false, all_inside = true;
    for (int s = 0; s < 64; ++s) {
      // The 8 corners first, then random interior points.
      const vec3 t = s < 8 ? vec3(s & 1, (s >> 1) & 1, (s >> 2) & 1) : vec3(unit(rng), unit(rng), unit(rng));
      const bool inside = projects_inside(vp, glm::mix(box.min, box.max, t));
      any_inside = any_inside || inside;
      all_inside = all_inside && inside;
    }
    if (any_inside) {
      EXPECT_NE(result, Containment::kOutside) << "trial " << trial;
    }
    if (result == Containment::kInside) {
      EXPECT_TRUE(all_inside) << "trial " << trial;
      ++checked_inside;
    }
    if (result == Containment::kOutside) ++checked_outside;
  }
  // Both verdicts were exercised, so the properties above were really tested.
  EXPECT_GT(checked_outside, 100);
  EXPECT_GT(checked_inside, 10);
}

TEST(Frustum, SphereClassifyIsConservativeAgainstSampledPoints) {
  const Camera c = test_camera();
  const mat4 vp = c.view_projection();
  const Frustum f = c.frustum();
  const std::vector<vec3> directions = sphere_directions(200);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> radius(0.05f, 2.0f);
  for (int trial = 0; trial < 1000; ++trial) {
    const Sphere s{random_point(rng, 8.0f), radius(rng)};
    bool any_inside = projects_inside(vp, s.center);
    for (const vec3& d : directions) any_inside = any_inside || projects_inside(vp, s.center + s.radius * d);
    if (any_inside) {
      EXPECT_TRUE(f.visible(s)) << "trial " << trial;
    }
  }
}

TEST(Bounds, AabbAndSphereOfPointsContainThePoints) {
  std::mt19937 rng(3);
  std::vector<vec3> points;
  for (int i = 0; i < 500; ++i) points.push_back(random_point(rng, 5.0f) + vec3(10.0f, 0.0f, 0.0f));
  const Aabb box = Aabb::of(points);
  const Sphere tight = Sphere::of(points);
  const Sphere loose = Sphere::around(box);
  for (const vec3& p : points) {
    EXPECT_TRUE(box.contains(p));
    EXPECT_LE(glm::length(p - tight.center), tight.radius * (1.0f + 1e-6f));
    EXPECT_LE(glm::length(p - loose.center), loose.radius * (1.0f + 1e-6f));
  }
  EXPECT_LE(tight.radius, loose.radius * (1.0f + 1e-6f));
  EXPECT_TRUE(Aabb{}.empty());
  EXPECT_EQ(Aabb{}.diagonal(), 0.0f);
  EXPECT_EQ(Sphere::around(Aabb{}).radius, 0.0f);
}

// Every sampled point of the sphere lands in NDC, and the sphere touches the
// view's limiting edge (top/bottom when wide, sides when tall).
void expect_framed(const Sphere& s, float fov_y, float aspect, vec3 from) {
  const Camera c = Camera::framing(s, fov_y, aspect, from);
  const mat4 vp = c.view_projection();
  float max_extent = 0.0f;
  for (const vec3& d : sphere_directions(20000)) {
    const vec4 clip = vp * vec4(s.center + s.radius * d, 1.0f);
    ASSERT_GT(clip.w, 0.0f);
    const vec3 ndc = vec3(clip) / clip.w;
    EXPECT_LE(std::abs(ndc.x), 1.0f + 1e-4f);
    EXPECT_LE(std::abs(ndc.y), 1.0f + 1e-4f);
    EXPECT_LE(std::abs(ndc.z), 1.0f + 1e-4f);  // fit_depth_range keeps it between the planes
    max_extent = std::max({max_extent, std::abs(ndc.x), std::abs(ndc.y)});
  }
  EXPECT_GT(max_extent, 0.95f) << "fov " << fov_y << " aspect " << aspect;
}

TEST(Camera, FramingFitsTheWholeSphereAndFillsTheView) {
  const Sphere s{{3.0f, -1.0f, 2.0f}, 2.5f};
  expect_framed(s, glm::radians(45.0f), 16.0f / 9.0f, {0.3f, 0.35f, 1.0f});
  expect_framed(s, glm::radians(60.0f), 9.0f / 16.0f, {-1.0f, 0.2f, 0.1f});
  expect_framed(s, glm::radians(30.0f), 1.0f, {0.0f, 0.0f, -1.0f});
}

TEST(Camera, FitDepthRangeKeepsTheSceneBetweenThePlanes) {
  Camera c = test_camera();
  const Sphere scene{{0.0f, 0.0f, -20.0f}, 4.0f};
  c.target = scene.center;
  c.fit_depth_range(scene);
  const float distance = glm::length(scene.center - c.eye);
  EXPECT_LT(c.z_near, distance - scene.radius);
  EXPECT_GT(c.z_far, distance + scene.radius);
  EXPECT_GT(c.z_near, 0.0f);
}

// Cameras whose view direction stays short of the controllers' pitch clamp.
std::vector<Camera> random_cameras() {
  std::mt19937 rng(5);
  std::vector<Camera> cameras;
  while (cameras.size() < 200) {
    Camera c;
    c.eye = random_point(rng, 10.0f);
    c.target = random_point(rng, 10.0f);
    const vec3 d = c.target - c.eye;
    if (glm::length(d) < 0.1f || std::abs(glm::normalize(d).y) > 0.99f) continue;
    cameras.push_back(c);
  }
  return cameras;
}

TEST(Controllers, OrbitLookingAtReproducesTheCamera) {
  for (const Camera& original : random_cameras()) {
    Camera c;
    OrbitController::looking_at(original).apply(c);
    EXPECT_LT(glm::length(c.eye - original.eye), 1e-4f * (1.0f + glm::length(original.eye)));
    EXPECT_GT(glm::dot(c.forward(), original.forward()), 1.0f - 1e-5f);
  }
}

TEST(Controllers, FlyLookingAtReproducesTheCamera) {
  for (const Camera& original : random_cameras()) {
    Camera c;
    FlyController::looking_at(original).apply(c);
    EXPECT_LT(glm::length(c.eye - original.eye), 1e-5f);
    EXPECT_GT(glm::dot(c.forward(), original.forward()), 1.0f - 1e-5f);
  }
}

TEST(Controllers, OrbitKeepsDistanceAndStopsShortOfThePoles) {
  OrbitController o;
  o.target = {1.0f, 2.0f, 3.0f};
  o.distance = 4.0f;
  o.rotate(0.7f, 10.0f);
  EXPECT_LE(o.pitch, 1.55f);
  EXPECT_NEAR(glm::length(o.eye() - o.target), 4.0f, 1e-4f);
  Camera c;
  o.apply(c);
  EXPECT_LT(std::abs(c.forward().y), 1.0f);  // never straight down: lookAt's up stays usable
  o.zoom(0.0f);
  EXPECT_GT(o.distance, 0.0f);
}

TEST(Controllers, FlyMovesInTheViewFrame) {
  FlyController f;
  f.yaw = 0.8f;
  f.pitch = -0.3f;
  const vec3 start = f.position;
  f.move({0.0f, 0.0f, 2.0f});
  EXPECT_LT(glm::length(f.position - (start + 2.0f * f.forward())), 1e-5f);
  const vec3 before_strafe = f.position;
  f.move({1.5f, 0.0f, 0.0f});
  const vec3 strafe = f.position - before_strafe;
  EXPECT_NEAR(glm::length(strafe), 1.5f, 1e-5f);
  EXPECT_NEAR(glm::dot(strafe, f.forward()), 0.0f, 1e-5f);
  EXPECT_NEAR(strafe.y, 0.0f, 1e-5f);  // strafing stays level
}

struct Vertex {
  float weight;
  vec3 position;
  vec2 uv;
};

TEST(StridedView, OfReadsOneMemberOfAnArrayOfStructs) {
  std::vector<Vertex> vertices;
  for (int i = 0; i < 10; ++i) vertices.push_back({-1.0f, vec3(i, 2.0f * i, -i), vec2(0.5f * i, 7.0f)});
  const auto positions = StridedView<vec3>::of(std::span<const Vertex>(vertices), &Vertex::position);
  const auto uvs = StridedView<vec2>::of(std::span<const Vertex>(vertices), &Vertex::uv);
  ASSERT_EQ(positions.size(), vertices.size());
  EXPECT_EQ(positions.stride(), sizeof(Vertex));
  std::size_t i = 0;
  for (const vec3& p : positions) {
    EXPECT_EQ(p, vertices[i].position);
    EXPECT_EQ(uvs[i], vertices[i].uv);
    ++i;
  }
  EXPECT_EQ(i, vertices.size());
  const Aabb box = Aabb::of(positions);
  EXPECT_EQ(box.min, vec3(0.0f, 0.0f, -9.0f));
  EXPECT_EQ(box.max, vec3(9.0f, 18.0f, 0.0f));
  EXPECT_TRUE(StridedView<vec3>::of(std::span<const Vertex>(), &Vertex::position).empty());
}

TEST(StridedView, SpanAndRawPointerAgree) {
  const std::vector<float> values{1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
  const StridedView<float> all{std::span<const float>(values)};
  const StridedView<float> every_other(values.data(), 3, 2 * sizeof(float));
  ASSERT_EQ(all.size(), 6u);
  ASSERT_EQ(every_other.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(every_other[i], all[2 * i]);
}

TEST(Result, CarriesAValueOrAnError) {
  Result<int> good = 42;
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 42);
  Result<int> bad = make_error("bunny.ply", "vertex 7 has a NaN coordinate");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "bunny.ply: vertex 7 has a NaN coordinate");

  Result<std::unique_ptr<int>> owned = std::make_unique<int>(5);
  std::unique_ptr<int> moved = std::move(owned).value();
  ASSERT_TRUE(moved);
  EXPECT_EQ(*moved, 5);

  const Result<void> done;
  EXPECT_TRUE(done.ok());
  const Result<void> failed = make_error("sky.exr", "no channel B");
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "sky.exr: no channel B");
}

// How many pixels a segment of length `edge` across the view (upright, centred on the
// view axis at `distance`) spans, by projecting its ends with the camera.
float projected_pixels(const Camera& camera, int height, float edge, float distance) {
  const vec3 forward = camera.forward();
  const vec3 up = glm::normalize(glm::cross(glm::cross(forward, camera.up), forward));
  const vec3 ahead = camera.eye + distance * forward;
  const vec4 a = camera.view_projection() * vec4(ahead - 0.5f * edge * up, 1.0f);
  const vec4 b = camera.view_projection() * vec4(ahead + 0.5f * edge * up, 1.0f);
  return std::abs(b.y / b.w - a.y / a.w) * 0.5f * float(height);
}

TEST(LodBands, ScreenKIsWhereLod0EdgesSpanThePixels) {
  // 90 degrees over 200 pixels: a focal length of 100 pixels; a 5 cm edge spans one
  // pixel at 5 m, two at 2.5 m.
  const float fov = 2.0f * std::atan(1.0f);
  EXPECT_NEAR(LodBands::screen_k(0.05f, fov, 200, 1.0f), 5.0f, 1e-5f);
  EXPECT_NEAR(LodBands::screen_k(0.05f, fov, 200, 2.0f), 2.5f, 1e-5f);
  EXPECT_NEAR(LodBands::screen_k(0.05f, fov, 400, 1.0f), 10.0f, 1e-5f);
  // The samples' camera: 45 degrees, 720 pixels; tan(22.5 degrees) = sqrt(2) - 1, so a
  // 1 cm edge spans 2 pixels at 0.01 * 360 / (sqrt(2) - 1) / 2 = 4.3456 m.
  EXPECT_NEAR(LodBands::screen_k(0.01f, glm::radians(45.0f), 720, 2.0f), 4.34558f, 1e-4f);

  // Against the projection: at every band's end, that LOD's edges (twice as long per
  // LOD) span the pixels asked for.
  Camera camera;
  camera.eye = {0.5f, 1.0f, 8.0f};
  camera.target = {0.0f, 0.0f, 0.0f};
  camera.fov_y = glm::radians(60.0f);
  camera.aspect = 16.0f / 9.0f;
  camera.z_near = 0.01f;
  camera.z_far = 1000.0f;
  const float edge = 0.02f, pixels = 3.0f;
  const LodBands bands{.k = LodBands::screen_k(edge, camera.fov_y, 1080, pixels), .s = 0.5f, .lod_count = 5};
  for (int lod = 0; lod + 1 < bands.lod_count; ++lod)
    EXPECT_NEAR(projected_pixels(camera, 1080, edge * std::exp2(float(lod)), bands.band_start(lod + 1)), pixels, 1e-3f)
        << "LOD " << lod;
}

TEST(LodBands, MeanEdgeLengthOfAnEquilateralMeshIsItsEdge) {
  // A 7 x 5 parallelogram of equilateral triangles of edge 0.3 (two per lattice cell),
  // its area summed as the callers do.
  const float e = 0.3f;
  const vec3 u{e, 0.0f, 0.0f}, v{0.5f * e, 0.0f, 0.5f * std::sqrt(3.0f) * e};
  double area = 0.0, triangles = 0.0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      const vec3 p = float(i) * u + float(j) * v;
      for (const auto& [a, b, c] :
           {std::array<vec3, 3>{p, p + u, p + v}, std::array<vec3, 3>{p + u, p + u + v, p + v}}) {
        area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
        triangles += 1.0;
      }
    }
  EXPECT_NEAR(LodBands::mean_edge_length(area, triangles), e, 1e-6f);
  // One right isosceles triangle of legs 1: area 1/2, e = sqrt(2 / sqrt(3)) = 1.074570.
  EXPECT_NEAR(LodBands::mean_edge_length(0.5, 1.0), 1.074570f, 1e-6f);
  // Four times the triangles on the same area (a LOD finer): half the edge.
  EXPECT_NEAR(LodBands::mean_edge_length(area, 4.0 * triangles), 0.5f * e, 1e-6f);
  EXPECT_EQ(LodBands::mean_edge_length(area, 0.0), 0.0f);
  EXPECT_EQ(LodBands::mean_edge_length(0.0, 3.0), 0.0f);
}

}  // namespace
}  // namespace ictinus

namespace ictinus {
namespace {

// core/frame.hpp: each up axis is taken to +Y by a proper rotation (x cross y is
// still z: no mirroring, so windings keep their side), units scale points only.
TEST(SourceFrame, EveryUpAxisGoesToYByARotationAndUnitsScalePoints) {
  const vec3 file_up[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  for (int a = 0; a < 6; ++a) {
    const SourceFrame f{Axis(a), 1.0};
    SCOPED_TRACE(std::string(to_string(f.up)));
    EXPECT_EQ(f.direction(file_up[a]), vec3(0, 1, 0));
    EXPECT_EQ(glm::cross(f.direction({1, 0, 0}), f.direction({0, 1, 0})), f.direction({0, 0, 1}));
    EXPECT_EQ(parse_axis(to_string(f.up)), f.up);
  }
  EXPECT_EQ(parse_axis("+Z"), Axis::kPosZ);
  EXPECT_FALSE(parse_axis("w"));
  const SourceFrame mm{Axis::kPosZ, 0.001};
  EXPECT_EQ(mm.point({1000, 2000, 3000}), vec3(1, 3, -2));
  EXPECT_EQ(mm.direction({0, 0, 1}), vec3(0, 1, 0)) << "directions are not scaled";
  EXPECT_EQ(parse_units("mm"), 0.001);
  EXPECT_EQ(parse_units("ft"), 0.3048);
  EXPECT_EQ(parse_units("2.5"), 2.5);
  for (const char* bad : {"-1", "0", "nan", "inf", "furlong", ""}) EXPECT_FALSE(parse_units(bad)) << bad;
}

}  // namespace
}  // namespace ictinus
