// AO and bent-normal baking (bake.hpp) on scenes with known answers: an open plane
// (AO 1, bent normal = normal), the foot of a wall (AO 1/2, bent normal tilted by
// atan(2 / pi) = 32.48 degrees) and the inside corner of a box (AO 1/4). The
// cosine-weighted visibility of a half or a quarter of the hemisphere is exactly
// 1/2 or 1/4; the mean visible direction is (4 / (3 pi), 2 / 3) in the plane of the
// tilt (integrals of x y and y^2 over the visible part). Also: the result depends
// only on the seed, not on the thread count; bad input is an error. AoCaster:
// the same values at arbitrary points.
#include <ictinus/shlight/bake.hpp>

#include "../common/quads.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace ictinus;
using namespace ictinus::shlight;

namespace {

using test_geometry::add_quad;

// A tiny up-facing triangle at p: its first vertex is where AO is measured.
std::uint32_t add_probe(Mesh& m, vec3 p) {
  const auto base = std::uint32_t(m.positions.size());
  const float e = 1e-3f;
  for (const vec3& q : {p, p + vec3(0, 0, e), p + vec3(e, 0, 0)}) {
    m.positions.push_back(q);
    m.normals.push_back({0, 1, 0});
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
  return base;
}

constexpr float kSize = 100.0f;  // walls and floor: large against the probes' 0.01 from the walls
constexpr float kNear = 0.01f;

void add_floor(Mesh& m, float x0, float z0) {
  add_quad(m, {x0, 0, z0}, {x0, 0, kSize}, {kSize, 0, kSize}, {kSize, 0, z0}, {0, 1, 0});
}
void add_wall_x0(Mesh& m, float z0) {  // the plane x = 0, facing +x
  add_quad(m, {0, 0, z0}, {0, kSize, z0}, {0, kSize, kSize}, {0, 0, kSize}, {1, 0, 0});
}
void add_wall_z0(Mesh& m) {  // the plane z = 0, facing +z
  add_quad(m, {0, 0, 0}, {kSize, 0, 0}, {kSize, kSize, 0}, {0, kSize, 0}, {0, 0, 1});
}

AoBakeOptions options(int rays = 1024) {
  AoBakeOptions o;
  o.rays_per_vertex = rays;
  o.bias = 1e-6f;  // the probes sit 0.01 from the walls
  return o;
}

float degrees_between(vec3 a, vec3 b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

TEST(AoBake, OpenPlaneIsUnoccludedWithTheNormalAsBentNormal) {
  Mesh plane;
  const int n = 16;
  for (int z = 0; z <= n; ++z)
    for (int x = 0; x <= n; ++x) {
      plane.positions.push_back({float(x) / n * 2 - 1, 0, float(z) / n * 2 - 1});
      plane.normals.push_back({0, 1, 0});
    }
  for (std::uint32_t z = 0; z < n; ++z)
    for (std::uint32_t x = 0; x < n; ++x) {
      const std::uint32_t a = z * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      plane.indices.insert(plane.indices.end(), {a, c, b, b, c, d});
    }
  auto bake = bake_ambient_occlusion(plane, options(256));
  ASSERT_TRUE(bake.ok()) << bake.error().message;
  for (std::size_t v = 0; v < plane.vertex_count(); ++v) {
    EXPECT_EQ(bake->ambient_occlusion[v], 1.0f) << "vertex " << v;
    EXPECT_LT(degrees_between(bake->bent_normals[v], {0, 1, 0}), 0.5f) << "vertex " << v;
  }
  EXPECT_EQ(bake->rays, plane.vertex_count() * 256u);
}

TEST(AoBake, FootOfAWallSeesHalfTheSky) {
  Mesh scene;
  add_floor(scene, 0, -kSize);
  add_wall_x0(scene, -kSize);
  const std::uint32_t probe = add_probe(scene, {kNear, 0, 0});
  auto bake = bake_ambient_occlusion(scene, options());
  ASSERT_TRUE(bake.ok()) << bake.error().message;
  std::printf("foot of a wall: AO %.4f (exact 0.5), bent normal %.2f deg from vertical (exact 32.48)\n",
              bake->ambient_occlusion[probe], degrees_between(bake->bent_normals[probe], {0, 1, 0}));
  EXPECT_NEAR(bake->ambient_occlusion[probe], 0.5f, 0.02f);
  const vec3 expected(4.0f / (3.0f * std::numbers::pi_v<float>), 2.0f / 3.0f, 0.0f);  // 32.48 deg toward +x
  EXPECT_LT(degrees_between(bake->bent_normals[probe], expected), 1.0f);
}

TEST(AoBake, InsideCornerOfABoxSeesAQuarterOfTheSky) {
  Mesh scene;
  add_floor(scene, 0, 0);
  add_wall_x0(scene, 0);
  add_wall_z0(scene);
  const std::uint32_t corner = add_probe(scene, {kNear, 0, kNear});
  const std::uint32_t edge = add_probe(scene, {kNear, 0, kSize / 2});  // far from the z = 0 wall
  auto bake = bake_ambient_occlusion(scene, options());
  ASSERT_TRUE(bake.ok()) << bake.error().message;
  std::printf("inside corner: AO %.4f (exact 0.25)\n", bake->ambient_occlusion[corner]);
  EXPECT_NEAR(bake->ambient_occlusion[corner], 0.25f, 0.02f);
  const float k = 4.0f / (3.0f * std::numbers::pi_v<float>);
  EXPECT_LT(degrees_between(bake->bent_normals[corner], {k, 2.0f / 3.0f, k}), 1.0f);
  // 50 from the far wall, whose top (100 high) still hides some of the visible half:
  // the cosine-weighted visibility of the quarter-sphere above the wall's edge.
  EXPECT_LT(bake->ambient_occlusion[edge], 0.5f);
  EXPECT_GT(bake->ambient_occlusion[edge], 0.25f);
}

TEST(AoBake, MaxDistanceIgnoresFarOccluders) {
  Mesh scene;
  add_floor(scene, 0, -kSize);
  add_wall_x0(scene, -kSize);
  const std::uint32_t probe = add_probe(scene, {5.0f, 0, 0});  // 5 from the wall
  AoBakeOptions o = options(512);
  o.max_distance = 1.0f;
  auto bake = bake_ambient_occlusion(scene, o);
  ASSERT_TRUE(bake.ok());
  EXPECT_EQ(bake->ambient_occlusion[probe], 1.0f);
  o.max_distance = 0.0f;
  auto unbounded = bake_ambient_occlusion(scene, o);
  ASSERT_TRUE(unbounded.ok());
  EXPECT_LT(unbounded->ambient_occlusion[probe], 0.9f);
}

TEST(AoBake, DependsOnTheSeedNotOnTheThreads) {
  Mesh scene;
  add_floor(scene, 0, 0);
  add_wall_x0(scene, 0);
  add_wall_z0(scene);
  for (int i = 0; i < 300; ++i) add_probe(scene, {0.05f + 0.3f * (i % 17), 0, 0.05f + 0.3f * (i / 17)});
  AoBakeOptions o = options(32);
  o.threads = 1;
  auto one = bake_ambient_occlusion(scene, o);
  o.threads = 3;
  auto three = bake_ambient_occlusion(scene, o);
  o.seed = 99;
  auto other_seed = bake_ambient_occlusion(scene, o);
  ASSERT_TRUE(one.ok() && three.ok() && other_seed.ok());
  EXPECT_EQ(one->ambient_occlusion, three->ambient_occlusion);
  for (std::size_t v = 0; v < scene.vertex_count(); ++v) EXPECT_EQ(one->bent_normals[v], three->bent_normals[v]);
  EXPECT_NE(one->ambient_occlusion, other_seed->ambient_occlusion);
}

TEST(AoBake, BadInputIsAnError) {
  Mesh scene;
  add_floor(scene, 0, 0);
  AoBakeOptions o;
  o.rays_per_vertex = 0;
  auto no_rays = bake_ambient_occlusion(scene, o);
  ASSERT_FALSE(no_rays.ok());
  EXPECT_NE(no_rays.error().message.find("rays_per_vertex"), std::string::npos);
  Mesh broken = scene;
  broken.indices[2] = 77;
  auto out_of_range = bake_ambient_occlusion(broken);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("mesh"), std::string::npos) << out_of_range.error().message;
  auto empty = bake_ambient_occlusion(Mesh());
  EXPECT_FALSE(empty.ok());
  Mesh zero_normal = scene;
  zero_normal.normals[1] = vec3(0.0f);
  auto zero = bake_ambient_occlusion(zero_normal);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("vertex 1 has a zero or non-finite normal"), std::string::npos)
      << zero.error().message;
}

// AoCaster: the same rays at arbitrary surface points (no probe triangles): the
// foot of a wall 1/2, the inside corner of a box 1/4, the open floor 1; and a
// point query at a vertex's position, normal and index equals the vertex bake.
TEST(AoCaster, PointQueriesMatchTheAnalyticValues) {
  Mesh scene;
  add_floor(scene, 0, 0);
  add_wall_x0(scene, 0);
  add_wall_z0(scene);
  auto caster = AoCaster::create(scene, options());
  ASSERT_TRUE(caster.ok()) << caster.error().message;
  const std::vector<vec3> points = {{kNear, 0, kNear}, {kNear, 0, kSize / 2}, {kSize / 2, 0, kNear}};
  const std::vector<vec3> normals(points.size(), vec3(0, 2, 0));  // any length
  std::vector<vec3> bent;
  auto ao = caster->occlusion(points, normals, &bent);
  ASSERT_TRUE(ao.ok()) << ao.error().message;
  std::printf("point queries: corner %.4f (exact 0.25)\n", (*ao)[0]);
  EXPECT_NEAR((*ao)[0], 0.25f, 0.02f);
  const float k = 4.0f / (3.0f * std::numbers::pi_v<float>);
  EXPECT_LT(degrees_between(bent[0], {k, 2.0f / 3.0f, k}), 1.0f);
  // The foot of one wall, 50 from the other (whose top still hides a little).
  for (int i = 1; i < 3; ++i) {
    EXPECT_LE((*ao)[std::size_t(i)], 0.5f + 0.02f);
    EXPECT_GT((*ao)[std::size_t(i)], 0.25f);
  }
  Mesh plane;
  add_floor(plane, -kSize, -kSize);
  auto open = AoCaster::create(plane, options(64));
  ASSERT_TRUE(open.ok());
  auto sky = open->occlusion(std::vector<vec3>{{1, 0, 2}, {-3, 0, 4}}, std::vector<vec3>(2, vec3(0, 1, 0)));
  ASSERT_TRUE(sky.ok());
  EXPECT_EQ((*sky)[0], 1.0f);
  EXPECT_EQ((*sky)[1], 1.0f);
}

TEST(AoCaster, AVertexQueryEqualsTheVertexBake) {
  Mesh scene;
  add_floor(scene, 0, 0);
  add_wall_x0(scene, 0);
  add_wall_z0(scene);
  for (int i = 0; i < 40; ++i) add_probe(scene, {0.05f + 0.3f * (i % 7), 0, 0.05f + 0.3f * (i / 7)});
  const AoBakeOptions o = options(64);
  auto bake = bake_ambient_occlusion(scene, o);
  auto caster = AoCaster::create(scene, o);
  ASSERT_TRUE(bake.ok() && caster.ok());
  // Vertices 20..39 as one batch numbered from 20.
  const std::span<const vec3> points(scene.positions.data() + 20, 20), normals(scene.normals.data() + 20, 20);
  auto ao = caster->occlusion(points, normals, nullptr, 20);
  ASSERT_TRUE(ao.ok());
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ((*ao)[i], bake->ambient_occlusion[20 + i]) << "vertex " << 20 + i;
}

TEST(AoCaster, BadInputIsAnError) {
  Mesh scene;
  add_floor(scene, 0, 0);
  auto caster = AoCaster::create(scene, options(8));
  ASSERT_TRUE(caster.ok());
  auto sizes = caster->occlusion(std::vector<vec3>(2, vec3(1)), std::vector<vec3>(1, vec3(0, 1, 0)));
  ASSERT_FALSE(sizes.ok());
  EXPECT_NE(sizes.error().message.find("2 points but 1 normals"), std::string::npos) << sizes.error().message;
  auto zero = caster->occlusion(std::vector<vec3>(1, vec3(1)), std::vector<vec3>(1, vec3(0)));
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("normal 0"), std::string::npos) << zero.error().message;
  auto nan = caster->occlusion(std::vector<vec3>(1, vec3(std::nanf(""))), std::vector<vec3>(1, vec3(0, 1, 0)));
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message.find("point 0"), std::string::npos) << nan.error().message;
  EXPECT_FALSE(AoCaster::create(Mesh()).ok());
}

}  // namespace
