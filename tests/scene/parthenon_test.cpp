// generate_parthenon against what the scene promises: the triangle budget, the
// temple's real dimensions and column count (counted independently, as connected
// components of the mesh), the stylobate's curvature, oriented closed parts that
// pb_geometry accepts, determinism, and clear errors for bad options.
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/scene/parthenon.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>

namespace ictinus::scene {
namespace {

struct Scene {
  Mesh mesh;
  ParthenonReport report;
};

// One generation per option set, shared by the tests of one process.
const Scene& scene(std::size_t triangles, std::uint32_t seed = 1, bool terrain = true, float rise = 0.06f) {
  static std::map<std::tuple<std::size_t, std::uint32_t, bool, float>, Scene> cache;
  const auto key = std::make_tuple(triangles, seed, terrain, rise);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  ParthenonOptions options;
  options.triangles = triangles;
  options.seed = seed;
  options.terrain = terrain;
  options.curvature_rise = rise;
  Scene s;
  auto mesh = generate_parthenon(options, {}, &s.report);
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error().message);
  if (mesh.ok()) s.mesh = std::move(mesh.value());
  return cache[key] = std::move(s);
}

// The triangles of one part as a mesh of its own (vertices renumbered).
Mesh submesh(const Mesh& mesh, const ScenePart& part) {
  Mesh out;
  out.positions.assign(mesh.positions.begin() + std::ptrdiff_t(part.first_vertex),
                       mesh.positions.begin() + std::ptrdiff_t(part.first_vertex + part.vertex_count));
  for (std::size_t i = 3 * part.first_triangle; i < 3 * (part.first_triangle + part.triangle_count); ++i) {
    EXPECT_GE(mesh.indices[i], part.first_vertex);
    EXPECT_LT(mesh.indices[i], part.first_vertex + part.vertex_count);
    out.indices.push_back(mesh.indices[i] - std::uint32_t(part.first_vertex));
  }
  return out;
}

// Signed volume by the divergence theorem: positive for outward-facing closed surfaces.
double signed_volume(const Mesh& m) {
  double v = 0.0;
  for (std::size_t i = 0; i < m.indices.size(); i += 3) {
    const glm::dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]), c(m.positions[m.indices[i + 2]]);
    v += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return v;
}

std::vector<const ScenePart*> parts_of(const ParthenonReport& r, PartKind kind) {
  std::vector<const ScenePart*> out;
  for (const ScenePart& p : r.parts)
    if (p.kind == kind) out.push_back(&p);
  return out;
}

const ScenePart* part_named(const ParthenonReport& r, const std::string& name) {
  for (const ScenePart& p : r.parts)
    if (p.name == name) return &p;
  return nullptr;
}

TEST(Parthenon, MeetsTheTriangleBudgetWithinTenPercent) {
  for (std::size_t budget : {60'000u, 150'000u, 300'000u}) {
    const Scene& s = scene(budget);
    const double t = double(s.mesh.triangle_count());
    EXPECT_NEAR(t, double(budget), 0.1 * double(budget)) << "budget " << budget;
    std::size_t sum = 0, vertices = 0;
    for (const ScenePart& p : s.report.parts) {
      EXPECT_EQ(p.first_triangle, sum) << p.name;  // parts tile the triangle array in order
      EXPECT_EQ(p.first_vertex, vertices) << p.name;
      sum += p.triangle_count;
      vertices += p.vertex_count;
    }
    EXPECT_EQ(sum, s.mesh.triangle_count());
    EXPECT_EQ(vertices, s.mesh.vertex_count());
    std::set<std::string> names;
    for (const ScenePart& p : s.report.parts) names.insert(p.name);
    EXPECT_EQ(names.size(), s.report.parts.size());  // part names are unique
    EXPECT_EQ(s.mesh.normals.size(), s.mesh.vertex_count());
    EXPECT_EQ(s.mesh.colors.size(), s.mesh.vertex_count());
    EXPECT_TRUE(validate_mesh(s.mesh, "parthenon").ok());
  }
}

double surface_area(const Mesh& m) {
  double area = 0.0;
  for (std::size_t i = 0; i < m.indices.size(); i += 3) {
    const glm::dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]), c(m.positions[m.indices[i + 2]]);
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return area;
}

TEST(Parthenon, DensityIsUniformOverTheTempleAndFollowsTheBudget) {
  // Triangles per square metre of the surface as generated, on parts of very
  // different shapes and sizes (slabs, walls, beams, a gable): equal within 25%.
  const Scene& s = scene(600'000);
  std::vector<double> densities;
  for (const char* name : {"step 3", "cella wall north 1", "architrave north", "cornice south", "roof south 1",
                           "metopes east", "pediment west"}) {
    const ScenePart* p = part_named(s.report, name);
    ASSERT_NE(p, nullptr) << name;
    densities.push_back(double(p->triangle_count) / surface_area(submesh(s.mesh, *p)));
  }
  const auto [lo, hi] = std::minmax_element(densities.begin(), densities.end());
  EXPECT_LT(*hi / *lo, 1.25);
  // Twice the budget: the same parts, none with fewer triangles, the large ones with
  // about twice as many (the minimum resolutions of small parts bind at low budgets,
  // so the rest get somewhat more than twice).
  const Scene& half = scene(300'000);
  ASSERT_EQ(half.report.parts.size(), s.report.parts.size());
  for (std::size_t i = 0; i < s.report.parts.size(); ++i)
    EXPECT_GE(s.report.parts[i].triangle_count, half.report.parts[i].triangle_count) << s.report.parts[i].name;
  const double ratio = double(part_named(s.report, "step 3")->triangle_count) /
                       double(part_named(half.report, "step 3")->triangle_count);
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.6);
}

// Union-find over the triangles' vertices: the mesh's connected components.
std::vector<Aabb> components(const Mesh& m) {
  std::vector<std::uint32_t> parent(m.vertex_count());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (std::size_t i = 0; i < m.indices.size(); i += 3)
    for (int k = 1; k < 3; ++k) parent[find(m.indices[i + k])] = find(m.indices[i]);
  std::map<std::uint32_t, Aabb> boxes;
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) boxes[find(v)].expand(m.positions[v]);
  std::vector<Aabb> out;
  for (auto& [root, box] : boxes) out.push_back(box);
  return out;
}

TEST(Parthenon, PeristyleHas8By17ColumnsCountedAsComponents) {
  const Scene& s = scene(200'000);
  // A standing column (shaft and echinus, without its abacus): 10.10 m high, about
  // 2 m across at the echinus, standing on the stylobate (y ~ 0).
  std::vector<vec2> centres;
  for (const Aabb& box : components(s.mesh)) {
    const vec3 e = box.extent();
    if (e.y > 9.9f && e.y < 10.3f && e.x > 1.8f && e.x < 2.2f && e.z > 1.8f && e.z < 2.2f &&
        std::fabs(box.min.y) < 0.1f)
      centres.push_back({box.center().x, box.center().z});
  }
  ASSERT_EQ(centres.size(), 46u);
  // On a rectangle's perimeter: 8 distinct x along the ends, 17 distinct z along the sides.
  std::set<int> xs, zs;
  for (const vec2& c : centres) {
    xs.insert(int(std::lround(c.x)));
    zs.insert(int(std::lround(c.y)));
  }
  EXPECT_EQ(xs.size(), 8u);
  EXPECT_EQ(zs.size(), 17u);
  EXPECT_EQ(parts_of(s.report, PartKind::kColumn).size(), 46u);
}

TEST(Parthenon, HasRealDimensions) {
  const Scene& s = scene(200'000);
  const ScenePart* stylobate = part_named(s.report, "step 3");
  ASSERT_NE(stylobate, nullptr);
  const vec3 e = stylobate->bounds.extent();
  EXPECT_NEAR(e.x, 30.9f, 0.15f);  // the Parthenon's stylobate: 30.88 x 69.50 m
  EXPECT_NEAR(e.z, 69.5f, 0.15f);
  // Column height to the top of the abacus: 10.43 m over the stylobate.
  const auto columns = parts_of(s.report, PartKind::kColumn);
  const auto capitals = parts_of(s.report, PartKind::kCapital);
  ASSERT_EQ(columns.size(), capitals.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    EXPECT_NEAR(capitals[c]->bounds.max.y - columns[c]->bounds.min.y, 10.43f, 0.08f) << columns[c]->name;
    // Lower diameter at the arrises: the widest ring in the bottom 0.3 m, about the axis.
    const Aabb& box = columns[c]->bounds;
    const vec2 axis(box.center().x, box.center().z);
    float widest = 0.0f;
    for (std::size_t v = columns[c]->first_vertex; v < columns[c]->first_vertex + columns[c]->vertex_count; ++v) {
      const vec3& p = s.mesh.positions[v];
      if (p.y < box.min.y + 0.3f) widest = std::max(widest, glm::length(vec2(p.x, p.z) - axis));
    }
    EXPECT_NEAR(2.0f * widest, 1.91f, 0.08f) << columns[c]->name;
  }
}

// Median height of the stylobate's top-surface vertices within 1.5 m of (x, z).
float stylobate_height(const Scene& s, float x, float z) {
  const ScenePart* top = part_named(s.report, "step 3");
  std::vector<float> ys;
  for (std::size_t v = top->first_vertex; v < top->first_vertex + top->vertex_count; ++v) {
    const vec3& p = s.mesh.positions[v];
    if (p.y > -0.2f && std::fabs(p.x - x) < 1.5f && std::fabs(p.z - z) < 1.5f) ys.push_back(p.y);
  }
  EXPECT_GE(ys.size(), 5u);
  std::nth_element(ys.begin(), ys.begin() + std::ptrdiff_t(ys.size() / 2), ys.end());
  return ys[ys.size() / 2];
}

TEST(Parthenon, StylobateRisesAtItsCentre) {
  const float hx = 0.5f * 30.88f - 1.6f, hz = 0.5f * 69.5f - 1.6f;  // just inside the corners
  for (float rise : {0.06f, 0.0f, 0.2f}) {
    const Scene& s = scene(200'000, 1, false, rise);
    const float centre = stylobate_height(s, 0.0f, 0.0f);
    float corners = 0.0f;
    for (float sx : {-1.0f, 1.0f})
      for (float sz : {-1.0f, 1.0f}) corners += 0.25f * stylobate_height(s, sx * hx, sz * hz);
    // The documented profile, rise * (1 - (u^2 + v^2) / 2) over the stylobate's
    // normalized coordinates, is rise * (1 - 0.857) at the sampled points; the
    // weathering noise (1.2 cm) averages down in the medians.
    const float u = hx / (0.5f * 30.88f), v = hz / (0.5f * 69.5f);
    EXPECT_NEAR(centre - corners, rise * 0.5f * (u * u + v * v), 0.01f) << "rise " << rise;
  }
}

TEST(Parthenon, IsAnOrientedManifoldWithOnlyTheTerrainOpen) {
  const Scene& s = scene(200'000);
  const MeshTopology t = analyze_topology(s.mesh);
  EXPECT_EQ(t.non_manifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.degenerate_triangles, 0u);
  const auto terrain = parts_of(s.report, PartKind::kTerrain);
  ASSERT_EQ(terrain.size(), 1u);
  const MeshTopology rock = analyze_topology(submesh(s.mesh, *terrain[0]));
  EXPECT_GT(rock.boundary_edges, 0u);
  EXPECT_EQ(t.boundary_edges, rock.boundary_edges);  // every open edge is the rock's border

  const Scene& bare = scene(200'000, 1, false);
  EXPECT_TRUE(analyze_topology(bare.mesh).closed());
  EXPECT_EQ(analyze_topology(bare.mesh).inconsistent_edges, 0u);
}

TEST(Parthenon, EveryTemplePartIsClosedAndFacesOutward) {
  const Scene& s = scene(200'000);
  for (const ScenePart& p : s.report.parts) {
    if (p.kind == PartKind::kTerrain) continue;
    const Mesh m = submesh(s.mesh, p);
    const MeshTopology t = analyze_topology(m);
    EXPECT_TRUE(t.closed()) << p.name << ": " << t.boundary_edges << " boundary edges";
    EXPECT_EQ(t.inconsistent_edges, 0u) << p.name;
    EXPECT_TRUE(p.closed) << p.name;
    EXPECT_GT(signed_volume(m), 0.0) << p.name << " faces inward";
  }
  // The stylobate slab: 30.88 x 0.51 x 69.5 m = 1094.6 m^3 (weathering only roughens it).
  const Mesh top = submesh(s.mesh, *part_named(s.report, "step 3"));
  EXPECT_NEAR(signed_volume(top), 30.88 * 0.51 * 69.5, 0.02 * 1094.6);
  // A column: the shaft's frustum with entasis, less 20 flutes, plus the echinus.
  // Bounds from the cylinder of the upper and the lower radius.
  for (const ScenePart* c : parts_of(s.report, PartKind::kColumn)) {
    const double v = signed_volume(submesh(s.mesh, *c));
    EXPECT_GT(v, kPi * 0.76 * 0.76 * 10.1) << c->name;
    EXPECT_LT(v, kPi * 1.0 * 1.0 * 10.1) << c->name;
  }
}

TEST(Parthenon, ChipsBiteOnlyNearEdgesAndOnlyInward) {
  ParthenonOptions options;
  options.triangles = 150'000;
  options.terrain = false;
  options.weathering = 0.0f;
  options.chipping = 0.0f;
  ParthenonReport report;
  auto smooth = generate_parthenon(options, {}, &report);
  options.chipping = 0.05f;
  auto chipped = generate_parthenon(options);
  ASSERT_TRUE(smooth.ok() && chipped.ok());
  ASSERT_EQ(smooth->indices, chipped->indices);
  const ScenePart& top = *part_named(report, "step 3");
  // Unweathered, the stylobate is its exact slab: the curvature bends it along y
  // (a shear, which keeps volume).
  const double slab = 30.88 * 0.51 * 69.5;
  EXPECT_NEAR(signed_volume(submesh(*smooth, top)), slab, 1e-4 * slab);
  EXPECT_LT(signed_volume(submesh(*chipped, top)), signed_volume(submesh(*smooth, top)));
  std::size_t moved = 0;
  for (std::size_t v = top.first_vertex; v < top.first_vertex + top.vertex_count; ++v) {
    const vec3 a = smooth->positions[v], b = chipped->positions[v];
    if (a == b) continue;
    ++moved;
    EXPECT_LE(glm::length(b - a), 0.05f + 1e-4f);
    // Unbend y, then the distance to the slab's nearest edge: the second smallest
    // distance to its faces (the smallest is 0, the face the vertex is on).
    const float u = 2.0f * a.x / 30.88f, w = 2.0f * a.z / 69.5f;
    const float y = a.y - 0.06f * (1.0f - 0.5f * (u * u + w * w));
    std::array<float, 3> d{15.44f - std::fabs(a.x), std::min(-y, y + 0.51f), 34.75f - std::fabs(a.z)};
    std::sort(d.begin(), d.end());
    EXPECT_LT(d[0], 1e-3f);
    EXPECT_LE(d[1], 0.15f + 1e-3f) << "a chip away from the edges at " << a.x << " " << a.y << " " << a.z;
  }
  EXPECT_GT(moved, 0u);
}

TEST(Parthenon, SameSeedSameMeshOtherSeedOtherWeathering) {
  const Scene& a = scene(150'000, 7);
  ParthenonOptions options;
  options.triangles = 150'000;
  options.seed = 7;
  auto again = generate_parthenon(options);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->positions.size(), a.mesh.positions.size());
  EXPECT_EQ(std::memcmp(again->positions.data(), a.mesh.positions.data(), a.mesh.positions.size() * sizeof(vec3)), 0);
  EXPECT_EQ(again->indices, a.mesh.indices);

  const Scene& b = scene(150'000, 8);
  ASSERT_EQ(b.mesh.indices, a.mesh.indices);  // the same parts and tessellation
  const ScenePart* stylobate = part_named(a.report, "step 3");
  std::size_t moved = 0;
  float largest = 0.0f;
  for (std::size_t v = stylobate->first_vertex; v < stylobate->first_vertex + stylobate->vertex_count; ++v) {
    const float d = glm::length(a.mesh.positions[v] - b.mesh.positions[v]);
    moved += d > 1e-4f;
    largest = std::max(largest, d);
  }
  EXPECT_GT(moved, stylobate->vertex_count / 2);        // the weathering differs almost everywhere
  EXPECT_LT(largest, 2.0f * (0.012f + 0.05f) + 1e-3f);  // but stays within the displacement amplitudes
}

TEST(Parthenon, RoofIsRuinedByTheMissingFraction) {
  for (float missing : {0.0f, 0.7f, 1.0f}) {
    ParthenonOptions options;
    options.triangles = 60'000;
    options.roof_missing = missing;
    options.terrain = false;
    ParthenonReport report;
    ASSERT_TRUE(generate_parthenon(options, {}, &report).ok());
    EXPECT_EQ(parts_of(report, PartKind::kRoof).size(), std::size_t(24 - std::lround(24 * missing)));
  }
}

TEST(Parthenon, PbGeometryBuildsAProgressiveMesh) {
  const Scene& s = scene(200'000);
  pb_geometry::BuildOptions options;
  options.lod_count = 3;
  pb_geometry::BuildReport report;
  auto pm = pb_geometry::build_progressive_mesh(s.mesh, options, {}, &report);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  EXPECT_EQ(pm->lod_count, 3);
  EXPECT_EQ(report.input_triangles, s.mesh.triangle_count());
  std::size_t fine = 0, coarse = 0;
  for (const auto& c : report.clusters) {
    fine += c.lods.front().triangles;
    coarse += c.lods.back().triangles;
  }
  EXPECT_EQ(fine, s.mesh.triangle_count());
  EXPECT_LT(coarse, fine / 4);  // two quarter steps: the weathered surface did simplify
}

TEST(Parthenon, MarbleIsWarmWhiteWithVeinsAndPatina) {
  double r = 0, g = 0, b = 0;
  float darkest = 1.0f, brightest = 0.0f;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const vec3 p(float(i % 200) * 0.173f, float(i / 200) * 0.211f, float(i % 37) * 0.5f);
    const vec3 c = parthenon_marble(p);
    EXPECT_EQ(c, parthenon_marble(p));
    ASSERT_TRUE(c.x >= 0 && c.x <= 1 && c.y >= 0 && c.y <= 1 && c.z >= 0 && c.z <= 1);
    r += c.x;
    g += c.y;
    b += c.z;
    darkest = std::min(darkest, c.x + c.y + c.z);
    brightest = std::max(brightest, c.x + c.y + c.z);
  }
  EXPECT_GT(r / n, 0.5);  // light
  EXPECT_GT(r, g);        // warm: red over green over blue
  EXPECT_GT(g, b);
  EXPECT_GT(brightest - darkest, 0.3f);  // veins and patina: not a flat colour

  const Scene& s = scene(60'000);
  const ScenePart* column = parts_of(s.report, PartKind::kColumn).front();
  for (std::size_t v = column->first_vertex; v < column->first_vertex + column->vertex_count; v += 97)
    EXPECT_EQ(vec3(s.mesh.colors[v]), parthenon_marble(s.mesh.positions[v]));
}

TEST(Parthenon, BadOptionsGiveOneClearError) {
  auto expect_error = [](ParthenonOptions o, const std::string& prefix) {
    auto r = generate_parthenon(o);
    ASSERT_FALSE(r.ok()) << prefix;
    EXPECT_EQ(r.error().message.rfind(prefix, 0), 0u) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  };
  ParthenonOptions o;
  o.triangles = 10;
  expect_error(o, "triangles: 10 ");
  o = {};
  o.triangles = 1'000'000'000;
  expect_error(o, "triangles: 1000000000 ");
  o = {};
  o.weathering = std::nanf("");
  expect_error(o, "weathering: ");
  o = {};
  o.chipping = -1.0f;
  expect_error(o, "chipping: ");
  o = {};
  o.curvature_rise = 3.0f;
  expect_error(o, "curvature rise: ");
  o = {};
  o.roof_missing = 1.5f;
  expect_error(o, "roof missing: ");
  o = {};
  o.terrain_density = 0.0f;
  expect_error(o, "terrain density: ");
}

TEST(Noise, IsSeededBoundedAndContinuous) {
  float lo = 0.0f, hi = 0.0f, jump = 0.0f;
  int differ = 0;
  for (int i = 0; i < 5000; ++i) {
    const vec3 p(float(i) * 0.0371f, float(i % 71) * 0.113f, float(i % 13) * 0.29f);
    const float a = gradient_noise(p, 1);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
    differ += std::fabs(a - gradient_noise(p, 2)) > 1e-3f;
    jump = std::max(jump, std::fabs(a - gradient_noise(p + vec3(1e-3f), 1)));
  }
  EXPECT_GT(lo, -1.5f);
  EXPECT_LT(hi, 1.5f);
  EXPECT_LT(lo, -0.3f);  // not flat
  EXPECT_GT(hi, 0.3f);
  EXPECT_GT(differ, 4000);                             // another seed is another field
  EXPECT_LT(jump, 0.02f);                              // continuous (Lipschitz ~ a few per unit)
  EXPECT_EQ(gradient_noise(vec3(3, -2, 5), 9), 0.0f);  // zero at lattice points (gradient noise)
}

TEST(ParthenonScene, StatueSpotsStandOnThePedimentFloorsFreeOfTheTemple) {
  const Scene& s = scene(600'000);
  const std::vector<StatueSpot> spots = pediment_statue_spots(3);
  ASSERT_EQ(spots.size(), 6u);
  for (const StatueSpot& spot : spots) {
    EXPECT_GT(spot.size.y, 1.5f) << "tall enough for a statue";
    EXPECT_GT(spot.size.x, 3.0f);
    const vec3 lo = spot.base - vec3(0.5f * spot.size.x, 0.0f, 0.5f * spot.size.z);
    const vec3 hi = spot.base + vec3(0.5f * spot.size.x, spot.size.y, 0.5f * spot.size.z);
    // Free: no vertex of the temple inside the box (the surface noise is 1.2 cm).
    std::size_t inside = 0, floor = 0;
    for (const vec3& p : s.mesh.positions) {
      const bool over = p.x > lo.x && p.x < hi.x && p.z > lo.z && p.z < hi.z;
      if (over && p.y > lo.y + 0.03f && p.y < hi.y) ++inside;
      if (over && std::fabs(p.y - lo.y) < 0.03f) ++floor;
    }
    EXPECT_EQ(inside, 0u) << "spot at " << spot.base.x << ", " << spot.base.z;
    EXPECT_GT(floor, 10u) << "nothing to stand on at " << spot.base.x << ", " << spot.base.z;
  }
  // The west pediment's places first, then the east's, mirrored.
  EXPECT_LT(spots[0].base.z, 0.0f);
  EXPECT_GT(spots[3].base.z, 0.0f);
  EXPECT_FLOAT_EQ(spots[0].base.z, -spots[3].base.z);
}

}  // namespace
}  // namespace ictinus::scene
