// Mesh loading and saving against the real CGAL meshes and against small files
// written here whose right answer is known: counts, closedness, normal
// orientation, welding, triangulation, round trips, glTF transforms and
// textures, and every kind of bad input the header promises an error for.
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/obj.hpp>
#include <ictinus/core/ply.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace ictinus {
namespace {

namespace fs = std::filesystem;

const fs::path kMeshDir = fs::path(ICTINUS_DATA_DIR) / "meshes";

fs::path temp_path(const std::string& name) {
  const fs::path dir =
      fs::path(testing::TempDir()) /
      ("ictinus_mesh_io_test_" + std::to_string(::getpid()));  // CTest runs tests in parallel processes
  fs::create_directories(dir);
  return dir / name;
}

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// Collects what a load logs, so tests can ask whether it warned.
struct LogCapture {
  std::vector<std::pair<LogLevel, std::string>> messages;
  Reporter reporter() {
    Reporter r;
    r.log = [this](LogLevel level, std::string_view text) { messages.emplace_back(level, std::string(text)); };
    return r;
  }
  bool has(LogLevel level, const std::string& part) const {
    for (const auto& [l, text] : messages)
      if (l == level && text.find(part) != std::string::npos) return true;
    return false;
  }
};

double triangle_area(const Mesh& m, std::size_t t) {
  const vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
             c = m.positions[m.indices[3 * t + 2]];
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

double total_area(const Mesh& m) {
  double area = 0.0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) area += triangle_area(m, t);
  return area;
}

// Positive for a closed mesh whose triangles wind counter-clockwise seen from outside.
double signed_volume(const Mesh& m) {
  double volume = 0.0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
        c(m.positions[m.indices[3 * t + 2]]);
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return volume;
}

// A UV sphere of unit radius: poles shared, so it is closed; counter-clockwise from outside.
Mesh make_sphere(int rings, int segments) {
  Mesh m;
  auto ring_vertex = [&](int ring, int segment) -> std::uint32_t {
    if (ring == 0) return 0;
    if (ring == rings) return 1;
    return 2 + (ring - 1) * segments + (segment % segments);
  };
  m.positions = {{0.0f, 1.0f, 0.0f}, {0.0f, -1.0f, 0.0f}};
  for (int i = 1; i < rings; ++i) {
    const float theta = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const float phi = 2.0f * kPi * j / segments;
      m.positions.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = ring_vertex(i, j), b = ring_vertex(i + 1, j), c = ring_vertex(i + 1, j + 1),
                          d = ring_vertex(i, j + 1);
      if (i != rings - 1) m.indices.insert(m.indices.end(), {a, c, b});
      if (i != 0) m.indices.insert(m.indices.end(), {a, d, c});
    }
  }
  return m;
}

// The sphere with every attribute the writers carry.
Mesh make_attributed_sphere() {
  Mesh m = make_sphere(12, 24);
  for (const vec3& p : m.positions) {
    m.normals.push_back(glm::normalize(p));
    m.uvs.emplace_back(0.5f + 0.5f * p.x, 0.25f + 0.5f * p.y * p.y);
    m.colors.emplace_back(0.5f + 0.5f * p.x, 0.5f + 0.5f * p.y, 0.2f, 1.0f);
  }
  return m;
}

// --- the real meshes ---------------------------------------------------------

struct RealMesh {
  const char* file;
  std::size_t vertices, triangles, boundary_edges;
};

class RealMeshTest : public testing::TestWithParam<RealMesh> {};

TEST_P(RealMeshTest, LoadsWithTheKnownCountsAndTopology) {
  const RealMesh expected = GetParam();
  const fs::path path = kMeshDir / expected.file;
  if (!fs::exists(path)) GTEST_SKIP() << path << " missing: run scripts/setup.sh";
  MeshLoadReport report;
  LogCapture log;
  const Result<Mesh> mesh = load_mesh(path, {}, log.reporter(), &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->vertex_count(), expected.vertices);
  EXPECT_EQ(mesh->triangle_count(), expected.triangles);
  EXPECT_EQ(report.topology.boundary_edges, expected.boundary_edges);
  EXPECT_EQ(report.topology.non_manifold_edges, 0u);
  EXPECT_EQ(report.topology.closed(), expected.boundary_edges == 0);
  EXPECT_EQ(report.welded_vertices, 0u);
  EXPECT_EQ(report.removed_degenerate, 0u);
  EXPECT_EQ(report.triangulated_polygons, 0u);
  EXPECT_FALSE(log.has(LogLevel::kWarning, ""));  // clean inputs load without warnings
  ASSERT_TRUE(report.computed_normals);
  ASSERT_EQ(mesh->normals.size(), mesh->vertex_count());
  for (const vec3& n : mesh->normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(CgalDemoMeshes, RealMeshTest,
                         testing::Values(RealMesh{"bunny00.off", 37706, 75408, 0},
                                         RealMesh{"refined_elephant.off", 44460, 88928, 0},
                                         RealMesh{"fandisk_large.off", 15843, 31682, 0},
                                         RealMesh{"ChineseDragon-10kv.off", 10000, 19994, 6},
                                         RealMesh{"lion-head.off", 8356, 16674, 36}),
                         [](const testing::TestParamInfo<RealMesh>& param) {
                           std::string name = fs::path(param.param.file).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(MeshNormals, ComputedNormalsOfTheBunnyPointOutward) {
  const fs::path path = kMeshDir / "bunny00.off";
  if (!fs::exists(path)) GTEST_SKIP() << path << " missing: run scripts/setup.sh";
  const Result<Mesh> mesh = load_mesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  ASSERT_GT(signed_volume(*mesh), 0.0);  // the file winds counter-clockwise from outside
  const vec3 centroid = mesh->bounds().center();
  double outward = 0.0, total = 0.0;
  std::size_t agreeing = 0;
  for (std::size_t t = 0; t < mesh->triangle_count(); ++t) {
    const std::uint32_t* tri = &mesh->indices[3 * t];
    const vec3 a = mesh->positions[tri[0]], b = mesh->positions[tri[1]], c = mesh->positions[tri[2]];
    const vec3 normal = glm::normalize(mesh->normals[tri[0]] + mesh->normals[tri[1]] + mesh->normals[tri[2]]);
    const double area = triangle_area(*mesh, t);
    outward += glm::dot(normal, (a + b + c) / 3.0f - centroid) * area;
    total += glm::length((a + b + c) / 3.0f - centroid) * area;
    if (glm::dot(normal, glm::cross(b - a, c - a)) > 0.0f) ++agreeing;
  }
  EXPECT_GT(outward, 0.5 * total);
  // Vertex normals agree with the winding of nearly every triangle they touch.
  EXPECT_GT(agreeing, mesh->triangle_count() * 99 / 100);
}

TEST(MeshNormals, ComputedNormalsOfASphereAreItsRadialDirections) {
  const fs::path path = temp_path("sphere.off");
  const Mesh sphere = make_sphere(16, 32);
  ASSERT_GT(signed_volume(sphere), 0.0);
  ASSERT_TRUE(save_mesh(path, sphere).ok());
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, {}, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_TRUE(report.computed_normals);
  EXPECT_TRUE(report.topology.closed());
  for (std::size_t v = 0; v < mesh->vertex_count(); ++v) {
    EXPECT_NEAR(glm::length(mesh->normals[v]), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(mesh->normals[v], glm::normalize(mesh->positions[v])), 0.99f) << "vertex " << v;
  }
}

TEST(MeshNormals, ComputeVertexNormalsWeightsByArea) {
  // Two triangles at vertex 0: a large one facing +z and a small one facing +x.
  Mesh m;
  m.positions = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, -1}, {0, 1, 0}};
  m.indices = {0, 1, 2, 0, 3, 4};
  compute_vertex_normals(m);
  EXPECT_GT(m.normals[0].z, 0.99f);  // area 50 against area 0.5
  EXPECT_GT(m.normals[0].x, 0.0f);
  EXPECT_NEAR(m.normals[3].x, 1.0f, 1e-6f);
}

// --- what loading repairs and reports -----------------------------------------

// A unit cube as six quads whose corners are separate "v" lines: 24 vertices, 8 positions.
std::string unwelded_cube_obj() {
  // Corner c is at (c & 1, c >> 1 & 1, c >> 2); each loop is counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::string obj;
  for (const auto& quad : quads)
    for (int corner : quad)
      obj += "v " + std::to_string(corner & 1) + " " + std::to_string((corner >> 1) & 1) + " " +
             std::to_string(corner >> 2) + "\n";
  for (int f = 0; f < 6; ++f)
    obj += "f " + std::to_string(4 * f + 1) + " " + std::to_string(4 * f + 2) + " " + std::to_string(4 * f + 3) + " " +
           std::to_string(4 * f + 4) + "\n";
  return obj;
}

TEST(MeshLoad, DuplicateObjVerticesAreWeldedIntoAClosedCube) {
  const fs::path path = temp_path("cube.obj");
  write_file(path, unwelded_cube_obj());
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, {}, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->vertex_count(), 8u);
  EXPECT_EQ(mesh->triangle_count(), 12u);
  EXPECT_EQ(report.welded_vertices, 16u);
  EXPECT_EQ(report.triangulated_polygons, 6u);
  EXPECT_TRUE(report.topology.closed());
  EXPECT_NEAR(total_area(*mesh), 6.0, 1e-6);
  EXPECT_NEAR(signed_volume(*mesh), 1.0, 1e-6);  // still wound outward

  MeshLoadOptions keep;
  keep.weld = false;
  const Result<Mesh> raw = load_mesh(path, keep, {}, &report);
  ASSERT_TRUE(raw.ok()) << raw.error().message;
  EXPECT_EQ(raw->vertex_count(), 24u);
  EXPECT_EQ(report.topology.boundary_edges, 24u);  // six separate quads
}

TEST(MeshLoad, QuadsAreFanTriangulatedKeepingTheirArea) {
  const fs::path off = temp_path("quad.off");
  write_file(off, "OFF\n5 2 0\n0 0 0\n2 0 0\n2 3 0\n0 3 0\n-1 1.5 0\n4 0 1 2 3\n3 0 3 4\n");
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(off, {}, {}, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->triangle_count(), 3u);
  EXPECT_EQ(report.triangulated_polygons, 1u);
  EXPECT_NEAR(total_area(*mesh), 6.0 + 1.5, 1e-6);
  for (const vec3& n : mesh->normals) EXPECT_GT(n.z, 0.999f);  // the fan keeps the winding

  const fs::path obj = temp_path("pentagon.obj");
  write_file(obj, "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n");
  const Result<Mesh> pentagon = load_mesh(obj, {}, {}, &report);
  ASSERT_TRUE(pentagon.ok()) << pentagon.error().message;
  EXPECT_EQ(pentagon->triangle_count(), 3u);
  EXPECT_EQ(report.triangulated_polygons, 1u);
  EXPECT_NEAR(total_area(*pentagon), 5.0, 1e-6);  // shoelace area of the convex pentagon
}

TEST(MeshLoad, ObjCornerUvsSplitVerticesAtASeam) {
  // Two triangles share the edge 2-3; the second face gives its corners other UVs.
  const fs::path path = temp_path("seam.obj");
  write_file(path,
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 0.25 0.75\n"
             "f 1/1 2/2 3/3\nf 1/5 3/6 4/4\n");
  const Result<Mesh> mesh = load_mesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  ASSERT_EQ(mesh->triangle_count(), 2u);
  EXPECT_EQ(mesh->vertex_count(), 6u);  // vertices 1 and 3 get a copy for the second face
  // Each corner carries the UV its face gave it, flipped to v = 0 at the top.
  const vec2 expected[6] = {{0, 1}, {1, 1}, {1, 0}, {0.5f, 0.5f}, {0.25f, 0.25f}, {0, 0}};
  for (int c = 0; c < 6; ++c) {
    const vec2 uv = mesh->uvs[mesh->indices[c]];
    EXPECT_NEAR(uv.x, expected[c].x, 1e-6f) << "corner " << c;
    EXPECT_NEAR(uv.y, expected[c].y, 1e-6f) << "corner " << c;
  }
  // Positions are untouched by the split.
  EXPECT_EQ(mesh->positions[mesh->indices[3]], vec3(0, 0, 0));
  EXPECT_EQ(mesh->positions[mesh->indices[4]], vec3(1, 1, 0));
}

TEST(MeshLoad, ObjNormalsThatDifferPerCornerAreReported) {
  // The first and third vertices sit on a crease: each face names its own normal for them.
  const fs::path path = temp_path("crease.obj");
  write_file(path,
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 1\nvn 0 0 1\nvn 0 -0.7071 0.7071\n"
             "f 1//1 2//1 3//1\nf 1//2 3//2 4//2\n");
  LogCapture log;
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, log.reporter(), &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_FALSE(report.computed_normals);
  EXPECT_TRUE(log.has(LogLevel::kWarning, "2 vertices have different normals"));
  EXPECT_NEAR(mesh->normals[1].z, 1.0f, 1e-6f);  // the second vertex only ever had one
}

TEST(MeshLoad, DegenerateTrianglesAreRemovedWithAWarning) {
  const fs::path path = temp_path("degenerate.off");
  // A good triangle, one with a repeated index and one with collinear corners.
  write_file(path, "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n3 0 0\n3 0 1 2\n3 0 1 1\n3 0 1 3\n");
  LogCapture log;
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, log.reporter(), &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->triangle_count(), 1u);
  EXPECT_EQ(report.removed_degenerate, 2u);
  EXPECT_EQ(report.topology.degenerate_triangles, 0u);
  EXPECT_TRUE(log.has(LogLevel::kWarning, "removed 2 degenerate"));

  MeshLoadOptions keep;
  keep.remove_degenerate = false;
  const Result<Mesh> kept = load_mesh(path, keep, {}, &report);
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_EQ(kept->triangle_count(), 3u);
  EXPECT_EQ(report.topology.degenerate_triangles, 2u);
}

TEST(MeshLoad, NonManifoldEdgesAreRepairedOrKeptAndReported) {
  const fs::path path = temp_path("fin.off");
  // Three triangles hinge on the edge 0-1.
  write_file(path, "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
  LogCapture log;
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, log.reporter(), &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  // Repaired: the first two (one each way) keep their shared edge, the third tears off it.
  EXPECT_EQ(mesh->triangle_count(), 3u);
  EXPECT_EQ(report.topology.non_manifold_edges, 0u);
  EXPECT_EQ(report.topology.inconsistent_edges, 0u);
  EXPECT_EQ(report.topology.boundary_edges, 7u);
  EXPECT_EQ(report.repaired.split_vertices, 2u);
  EXPECT_EQ(mesh->vertex_count(), 7u);
  EXPECT_TRUE(log.has(LogLevel::kWarning, "repaired to a manifold"));

  MeshLoadOptions keep;
  keep.repair = false;
  const Result<Mesh> kept = load_mesh(path, keep, log.reporter(), &report);
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_EQ(report.topology.non_manifold_edges, 1u);
  EXPECT_EQ(report.topology.boundary_edges, 6u);
  EXPECT_FALSE(report.topology.closed());
  EXPECT_EQ(report.topology.first_non_manifold_edge, (std::array<std::uint32_t, 2>{0, 1}));
  EXPECT_TRUE(log.has(LogLevel::kWarning, "non-manifold"));
}

// Whether the triangles around every vertex form one fan: each triangle (v, a, b)
// links a -> b, and with every directed edge used once the links make one chain or
// one cycle (what pb_geometry's simplifier needs).
bool every_vertex_one_fan(const Mesh& m) {
  std::vector<std::map<std::uint32_t, std::uint32_t>> links(m.vertex_count());
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (!links[m.indices[3 * t + k]].emplace(m.indices[3 * t + (k + 1) % 3], m.indices[3 * t + (k + 2) % 3]).second)
        return false;
  for (const auto& fan : links) {
    if (fan.empty()) continue;
    std::set<std::uint32_t> targets;
    for (const auto& [a, b] : fan) targets.insert(b);
    std::vector<std::uint32_t> starts;
    for (const auto& [a, b] : fan)
      if (!targets.count(a)) starts.push_back(a);
    if (starts.size() > 1) return false;
    // Walk the chain from its start (or the cycle from anywhere, back to where it began).
    const std::uint32_t start = starts.empty() ? fan.begin()->first : starts.front();
    std::size_t walked = 0;
    for (auto it = fan.find(start); it != fan.end() && walked <= fan.size(); it = fan.find(it->second)) {
      ++walked;
      if (it->second == start) break;
    }
    if (walked != fan.size()) return false;
  }
  return true;
}

TEST(MeshOps, RepairLeavesAManifoldAlone) {
  Mesh m;  // a 3 x 3 grid of quads, open border, consistently oriented
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) m.positions.push_back({float(x), float(y), 0.0f});
  for (std::uint32_t y = 0; y < 3; ++y)
    for (std::uint32_t x = 0; x < 3; ++x) {
      const std::uint32_t i = 4 * y + x;
      m.indices.insert(m.indices.end(), {i, i + 1, i + 5, i, i + 5, i + 4});
    }
  const Mesh before = m;
  const ManifoldRepair r = repair_manifold(m);
  EXPECT_EQ(r.total(), 0u);
  EXPECT_EQ(m.indices, before.indices);
  EXPECT_EQ(m.positions, before.positions);
}

TEST(MeshOps, RepairMakesAnyTriangleSoupAManifoldWithoutMovingATriangle) {
  {  // The check itself: a bow tie (two triangles meeting at vertex 0 only) fails it until repaired.
    Mesh bow_tie;
    bow_tie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    bow_tie.indices = {0, 1, 2, 0, 3, 4};
    EXPECT_FALSE(every_vertex_one_fan(bow_tie));
    EXPECT_EQ(repair_manifold(bow_tie).split_vertices, 1u);
    EXPECT_TRUE(every_vertex_one_fan(bow_tie));
  }
  // Random triangles over few vertices: non-manifold edges, bow ties, flips and
  // duplicates everywhere. Afterwards: no bad edge, one fan per vertex, and every
  // kept triangle where it was (its corners' positions), attributes copied along.
  std::mt19937 rng(7);
  for (int round = 0; round < 50; ++round) {
    Mesh m;
    const std::uint32_t n = 6 + round % 10;
    for (std::uint32_t v = 0; v < n; ++v) {
      m.positions.push_back({float(v), float(v * v % 7), float(v % 3)});
      m.colors.push_back({float(v) / float(n), 0.5f, 0.25f, 1.0f});
    }
    std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
    for (int t = 0; t < 40; ++t) {
      std::uint32_t a = pick(rng), b = pick(rng), c = pick(rng);
      if (a == b || b == c || a == c) continue;
      m.indices.insert(m.indices.end(), {a, b, c});
    }
    std::set<std::array<std::uint32_t, 3>> distinct;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      std::array<std::uint32_t, 3> k{m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]};
      std::sort(k.begin(), k.end());
      distinct.insert(k);
    }
    const Mesh before = m;
    const ManifoldRepair r = repair_manifold(m);
    ASSERT_EQ(m.triangle_count(), distinct.size()) << "round " << round;
    EXPECT_EQ(r.duplicate_triangles, before.triangle_count() - distinct.size());
    const MeshTopology topology = analyze_topology(m);
    EXPECT_EQ(topology.non_manifold_edges, 0u) << "round " << round;
    EXPECT_EQ(topology.inconsistent_edges, 0u) << "round " << round;
    EXPECT_TRUE(every_vertex_one_fan(m)) << "round " << round;
    ASSERT_EQ(m.colors.size(), m.positions.size());
    // The kept triangles are the first of each duplicate set, in order, at their places.
    std::set<std::array<std::uint32_t, 3>> seen;
    std::size_t kept = 0;
    for (std::size_t t = 0; t < before.triangle_count(); ++t) {
      std::array<std::uint32_t, 3> k{before.indices[3 * t], before.indices[3 * t + 1], before.indices[3 * t + 2]};
      std::sort(k.begin(), k.end());
      if (!seen.insert(k).second) continue;
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(m.positions[m.indices[3 * kept + c]], before.positions[before.indices[3 * t + c]]);
        EXPECT_EQ(m.colors[m.indices[3 * kept + c]], before.colors[before.indices[3 * t + c]]);
      }
      ++kept;
    }
  }
}

TEST(MeshOps, TopologyFindsInconsistentlyOrientedNeighbours) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.indices = {0, 1, 2, 1, 3, 2};  // consistent: edge 1-2 used both ways
  EXPECT_EQ(analyze_topology(m).inconsistent_edges, 0u);
  m.indices = {0, 1, 2, 2, 3, 1};  // the second flipped: both triangles use edge 1 -> 2
  const MeshTopology flipped = analyze_topology(m);
  EXPECT_EQ(flipped.inconsistent_edges, 1u);
  EXPECT_EQ(flipped.first_inconsistent_edge, (std::array<std::uint32_t, 2>{1, 2}));
}

TEST(MeshOps, WeldMergesOnlyBitIdenticalVertices) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {0, 0.5f}, {1, 1}};  // vertex 4 differs from 2 by its UV only
  m.indices = {0, 1, 2, 3, 5, 4};
  EXPECT_EQ(weld_vertices(m), 1u);
  ASSERT_EQ(m.vertex_count(), 5u);
  EXPECT_EQ(m.indices[3], m.indices[1]);
  EXPECT_NE(m.indices[5], m.indices[2]);
  for (std::size_t i = 0; i < m.indices.size(); ++i) EXPECT_LT(m.indices[i], m.vertex_count());
  EXPECT_EQ(weld_vertices(m), 0u);  // idempotent
}

// --- round trips --------------------------------------------------------------

class RoundTripTest : public testing::TestWithParam<const char*> {};

TEST_P(RoundTripTest, SaveThenLoadKeepsEveryAttribute) {
  const Mesh original = make_attributed_sphere();
  const fs::path path = temp_path(std::string("round_trip") + GetParam());
  ASSERT_TRUE(save_mesh(path, original).ok());
  MeshLoadReport report;
  const Result<Mesh> loaded = load_mesh(path, {}, {}, &report);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->vertex_count(), original.vertex_count());
  EXPECT_EQ(loaded->indices, original.indices);
  EXPECT_FALSE(report.computed_normals);
  EXPECT_TRUE(report.topology.closed());
  ASSERT_EQ(loaded->normals.size(), original.vertex_count());
  ASSERT_EQ(loaded->uvs.size(), original.vertex_count());
  ASSERT_EQ(loaded->colors.size(), original.vertex_count());
  for (std::size_t v = 0; v < original.vertex_count(); ++v) {
    EXPECT_EQ(loaded->positions[v], original.positions[v]) << "vertex " << v;  // written exactly
    EXPECT_LT(glm::length(loaded->normals[v] - original.normals[v]), 1e-6f) << "vertex " << v;
    EXPECT_LT(glm::length(loaded->uvs[v] - original.uvs[v]), 1e-6f) << "vertex " << v;
    // 8-bit sRGB in PLY and OFF: half a step is at most 0.5/255 * (linear slope) < 0.005.
    EXPECT_LT(glm::length(vec3(loaded->colors[v]) - vec3(original.colors[v])), 0.01f) << "vertex " << v;
    EXPECT_NEAR(loaded->colors[v].w, 1.0f, 1e-6f);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTripTest, testing::Values(".ply", ".obj", ".off"),
                         [](const testing::TestParamInfo<const char*>& param) { return std::string(param.param + 1); });

// --- glTF -----------------------------------------------------------------------

std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t chunk = 0;
    for (std::size_t k = 0; k < n; ++k)
      chunk |= std::uint32_t(static_cast<unsigned char>(bytes[i + k])) << (16 - 8 * k);
    out += alphabet[(chunk >> 18) & 63];
    out += alphabet[(chunk >> 12) & 63];
    out += n > 1 ? alphabet[(chunk >> 6) & 63] : '=';
    out += n > 2 ? alphabet[chunk & 63] : '=';
  }
  return out;
}

template <typename T>
void append_raw(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// The 2x2 RGBA texture of the test quad: red, green / blue, half-transparent white.
const std::uint8_t kTexture[2][2][4] = {{{255, 0, 0, 255}, {0, 255, 0, 255}}, {{0, 0, 255, 255}, {255, 255, 255, 128}}};

std::string texture_png() {
  cv::Mat bgra(2, 2, CV_8UC4);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      bgra.at<cv::Vec4b>(y, x) = {kTexture[y][x][2], kTexture[y][x][1], kTexture[y][x][0], kTexture[y][x][3]};
  std::vector<std::uint8_t> png;
  EXPECT_TRUE(cv::imencode(".png", bgra, png));
  return std::string(png.begin(), png.end());
}

const vec3 kQuadPositions[4] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
const vec2 kQuadUvs[4] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};

// One buffer: interleaved position + uv (stride 20), then u16 indices.
std::string quad_buffer() {
  std::string bytes;
  for (int v = 0; v < 4; ++v) {
    append_raw(bytes, kQuadPositions[v]);
    append_raw(bytes, kQuadUvs[v]);
  }
  for (std::uint16_t i : {0, 1, 2, 0, 2, 3}) append_raw(bytes, i);
  return bytes;
}

// Where the quad goes: the parent and child node properties, and the world matrix they make.
struct QuadPlacement {
  std::string parent = R"("translation": [10, 20, 30])";
  std::string child = R"("scale": [1, 1, 1])";
  mat4 world = glm::translate(mat4(1.0f), vec3(10, 20, 30));
};

// The JSON of the textured quad under `placement`; `buffer_uri` empty for GLB.
std::string quad_gltf_json(const std::string& buffer_uri, std::size_t buffer_size, const QuadPlacement& placement) {
  const std::string uri = buffer_uri.empty() ? "" : "\"uri\": \"" + buffer_uri + "\", ";
  return R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{)" +
         placement.parent + R"(, "children": [1]}, {"mesh": 0, )" + placement.child + R"(}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
  "materials": [{"name": "tiles", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 1], "baseColorTexture": {"index": 0}}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "data:image/png;base64,)" +
         base64(texture_png()) + R"("}],
  "buffers": [{)" +
         uri + "\"byteLength\": " + std::to_string(buffer_size) + R"(}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 80, "byteStride": 20},
                  {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [2, 1, 0]},
    {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"}]
})";
}

std::string quad_gltf(const QuadPlacement& placement) {
  const std::string buffer = quad_buffer();
  return quad_gltf_json("data:application/octet-stream;base64," + base64(buffer), buffer.size(), placement);
}

void expect_textured_quad(const Result<Mesh>& mesh, const mat4& world) {
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  ASSERT_EQ(mesh->vertex_count(), 4u);
  ASSERT_EQ(mesh->triangle_count(), 2u);
  for (int v = 0; v < 4; ++v) {
    const vec3 expected = vec3(world * vec4(kQuadPositions[v], 1.0f));
    EXPECT_LT(glm::length(mesh->positions[v] - expected), 1e-5f) << "vertex " << v;
    EXPECT_EQ(mesh->uvs[v], kQuadUvs[v]) << "vertex " << v;
  }
  // Every placement here keeps the quad in a z = constant plane; its front faces +z, mirrored or not.
  for (const vec3& n : mesh->normals) EXPECT_GT(n.z, 0.999f);
  ASSERT_EQ(mesh->materials.size(), 1u);
  EXPECT_EQ(mesh->triangle_materials, (std::vector<std::uint32_t>{0, 0}));
  const Material& material = mesh->materials[0];
  EXPECT_EQ(material.name, "tiles");
  EXPECT_EQ(material.base_color, vec4(0.5f, 0.25f, 1.0f, 1.0f));
  const Image8& texture = material.base_color_texture;
  ASSERT_EQ(texture.width, 2);
  ASSERT_EQ(texture.height, 2);
  ASSERT_EQ(texture.channels, 4);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      for (int c = 0; c < 4; ++c)
        EXPECT_EQ(texture.at(x, y, c), kTexture[y][x][c]) << x << "," << y << " channel " << c;
}

TEST(MeshGltf, TexturedQuadLoadsWithItsTransformUvsAndTexture) {
  const QuadPlacement translated;
  const fs::path path = temp_path("quad.gltf");
  write_file(path, quad_gltf(translated));
  expect_textured_quad(load_mesh(path), translated.world);
}

TEST(MeshGltf, RotationAndMatrixNodesComposeParentFirst) {
  QuadPlacement placement;
  placement.parent = R"("translation": [10, 20, 30], "rotation": [0, 0, 0.7071067811865476, 0.7071067811865476])";
  placement.child =
      R"("matrix": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1])";  // column-major: scale x by 2, then z += 5
  placement.world = glm::translate(mat4(1.0f), vec3(10, 20, 30)) * glm::rotate(mat4(1.0f), kPi / 2, vec3(0, 0, 1)) *
                    glm::translate(mat4(1.0f), vec3(0, 0, 5)) * glm::scale(mat4(1.0f), vec3(2, 1, 1));
  const fs::path path = temp_path("rotated.gltf");
  write_file(path, quad_gltf(placement));
  expect_textured_quad(load_mesh(path), placement.world);
}

TEST(MeshGltf, MirroringNodeKeepsTrianglesFrontFacing) {
  QuadPlacement mirrored;
  mirrored.child = R"("scale": [-1, 1, 1])";
  mirrored.world = glm::scale(mirrored.world, vec3(-1, 1, 1));
  const fs::path path = temp_path("mirrored.gltf");
  write_file(path, quad_gltf(mirrored));
  expect_textured_quad(load_mesh(path), mirrored.world);
}

TEST(MeshGltf, GlbWithABinaryChunkLoadsTheSameQuad) {
  const QuadPlacement translated;
  std::string bin = quad_buffer();
  std::string json = quad_gltf_json("", bin.size(), translated);
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string glb;
  append_raw(glb, std::uint32_t{0x46546C67});  // "glTF"
  append_raw(glb, std::uint32_t{2});
  append_raw(glb, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  append_raw(glb, static_cast<std::uint32_t>(json.size()));
  append_raw(glb, std::uint32_t{0x4E4F534A});  // "JSON"
  glb += json;
  append_raw(glb, static_cast<std::uint32_t>(bin.size()));
  append_raw(glb, std::uint32_t{0x004E4942});  // "BIN\0"
  glb += bin;
  const fs::path path = temp_path("quad.glb");
  write_file(path, glb);
  expect_textured_quad(load_mesh(path), translated.world);
}

TEST(MeshGltf, IndexOutOfRangeIsAnError) {
  std::string buffer = quad_buffer();
  const std::uint16_t bad = 4;
  std::memcpy(&buffer[80 + 2 * 5], &bad, sizeof bad);  // last index: vertex 4 of 4
  const fs::path path = temp_path("bad_index.gltf");
  write_file(path, quad_gltf_json("data:application/octet-stream;base64," + base64(buffer), buffer.size(), {}));
  const Result<Mesh> mesh = load_mesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("bad_index.gltf"), std::string::npos);
  EXPECT_NE(mesh.error().message.find("out of range"), std::string::npos) << mesh.error().message;
}

// --- bad input ------------------------------------------------------------------

void expect_error(const Result<Mesh>& mesh, const fs::path& path, const std::string& part) {
  ASSERT_FALSE(mesh.ok()) << path << " loaded";
  EXPECT_NE(mesh.error().message.find(path.filename().string()), std::string::npos) << mesh.error().message;
  EXPECT_NE(mesh.error().message.find(part), std::string::npos) << mesh.error().message;
}

TEST(MeshErrors, MissingFile) {
  const fs::path path = temp_path("does_not_exist.ply");
  expect_error(load_mesh(path), path, "no such file");
}

TEST(MeshErrors, UnknownExtensionListsTheSupportedOnes) {
  const fs::path path = temp_path("mesh.xyz");
  write_file(path, "0 0 0\n");
  expect_error(load_mesh(path), path, ".ply .obj .off .gltf .glb");
  EXPECT_FALSE(save_mesh(temp_path("mesh.stl"), make_sphere(4, 4)).ok());
}

TEST(MeshErrors, TruncatedBinaryPlyIsNamedTruncated) {
  const fs::path whole = temp_path("whole.ply");
  ASSERT_TRUE(save_mesh(whole, make_attributed_sphere()).ok());
  const std::string bytes = read_file(whole);
  const fs::path half = temp_path("half.ply");
  write_file(half, bytes.substr(0, bytes.size() / 2));
  expect_error(load_mesh(half), half, "truncated");
  // Cut exactly after the vertex block: no read fails inside an element.
  const std::size_t header = bytes.find("end_header\n") + 11;
  const std::size_t vertex_bytes = (3 + 3 + 2) * 4 + 4;
  const fs::path faceless = temp_path("faceless.ply");
  write_file(faceless, bytes.substr(0, header + make_attributed_sphere().vertex_count() * vertex_bytes));
  expect_error(load_mesh(faceless), faceless, "truncated");
}

TEST(MeshErrors, TruncatedAsciiPlyIsNamedTruncated) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2";
  const fs::path complete = temp_path("complete.ply");  // no newline at the end: still complete
  write_file(complete, ply);
  const Result<Mesh> mesh = load_mesh(complete);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->triangle_count(), 2u);
  // Ends cleanly after the first face's last index.
  const fs::path one_face = temp_path("one_face.ply");
  write_file(one_face, ply.substr(0, ply.find("\n3 1 3 2")));
  expect_error(load_mesh(one_face), one_face, "truncated");
  // Ends inside the vertex list.
  const fs::path cut = temp_path("cut_vertices.ply");
  write_file(cut, ply.substr(0, ply.find("0 1 0")));
  expect_error(load_mesh(cut), cut, "truncated");
  // Ends inside the header.
  const fs::path headless = temp_path("headless.ply");
  write_file(headless, ply.substr(0, ply.find("end_header")));
  expect_error(load_mesh(headless), headless, "end_header");
}

TEST(MeshErrors, TruncatedOffIsNamedTruncated) {
  const fs::path bunny = kMeshDir / "bunny00.off";
  if (!fs::exists(bunny)) GTEST_SKIP() << bunny << " missing: run scripts/setup.sh";
  const std::string bytes = read_file(bunny);
  for (const double fraction : {0.3, 0.75}) {  // in the vertex list, in the face list
    const fs::path cut = temp_path("bunny_" + std::to_string(int(fraction * 100)) + ".off");
    write_file(cut, bytes.substr(0, static_cast<std::size_t>(bytes.size() * fraction)));
    expect_error(load_mesh(cut), cut, "truncated");
  }
  const fs::path tiny = temp_path("tiny_cut.off");
  write_file(tiny, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n");
  expect_error(load_mesh(tiny), tiny, "truncated");
}

// A binary PLY written byte by byte, so that it can hold what save_mesh refuses.
std::string binary_ply(const std::vector<vec3>& positions, const std::vector<std::uint32_t>& indices) {
  std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(positions.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(indices.size() / 3) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const vec3& p : positions) append_raw(out, p);
  for (std::size_t i = 0; i < indices.size(); i += 3) {
    append_raw(out, std::uint8_t{3});
    for (int c = 0; c < 3; ++c) append_raw(out, static_cast<std::int32_t>(indices[i + c]));
  }
  return out;
}

TEST(MeshErrors, NonFiniteVertexIsNamed) {
  const fs::path ply = temp_path("nan.ply");
  write_file(ply, binary_ply({{0, 0, 0}, {1, std::nanf(""), 0}, {0, 1, 0}, {1, 1, 0}}, {0, 1, 2, 1, 3, 2}));
  expect_error(load_mesh(ply), ply, "vertex 1 has a non-finite coordinate");

  const fs::path off = temp_path("nan.off");
  write_file(off, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 nan 0\n1 1 0\n3 0 1 2\n3 1 3 2\n");
  expect_error(load_mesh(off), off, "vertex 2");
  expect_error(load_mesh(off), off, "finite");

  Mesh m = make_sphere(4, 4);
  m.positions[3].x = INFINITY;
  EXPECT_FALSE(save_mesh(temp_path("inf.ply"), m).ok());
}

TEST(MeshErrors, IndexOutOfRangeIsNamed) {
  const fs::path off = temp_path("bad_index.off");
  write_file(off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  expect_error(load_mesh(off), off, "refers to vertex 7");
  const fs::path obj = temp_path("bad_index.obj");
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_error(load_mesh(obj), obj, "line 4: f 1 2 9: corner 3 '9': refers to vertex 9, and 3 are defined so far");
}

TEST(MeshErrors, NoTrianglesIsAnError) {
  const fs::path off = temp_path("points.off");
  write_file(off, "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  expect_error(load_mesh(off), off, "no triangles");
  const fs::path flat = temp_path("all_degenerate.off");
  write_file(flat, "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  expect_error(load_mesh(flat), flat, "no triangles");
}

TEST(MeshErrors, GarbageIsAnErrorNotACrash) {
  for (const char* name : {"garbage.ply", "garbage.off", "garbage.gltf", "garbage.glb"}) {
    const fs::path path = temp_path(name);
    write_file(path, "this is not a mesh\n\x01\x02\x03");
    const Result<Mesh> mesh = load_mesh(path);
    ASSERT_FALSE(mesh.ok()) << name;
    EXPECT_NE(mesh.error().message.find(name), std::string::npos) << mesh.error().message;
  }
}

TEST(MeshErrors, AnUnreadableFileSaysSoNotThatItIsCorrupt) {
  const fs::path path = temp_path("locked.ply");
  write_file(path, "ply\nformat ascii 1.0\nend_header\n");
  fs::permissions(path, fs::perms::none);
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {  // root reads it anyway
    std::fclose(f);
    GTEST_SKIP() << "this user reads files without permission (root)";
  }
  expect_error(load_mesh(path), path, "cannot open: Permission denied");
}

TEST(MeshErrors, ANegativePlyCountIsNamedAsSuch) {
  const fs::path path = temp_path("negative.ply");
  write_file(path, "ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nend_header\n");
  expect_error(load_mesh(path), path, "element 'vertex' has count '-5'");
}

TEST(MeshErrors, AFolderIsNotAMesh) {
  const fs::path path = temp_path("folder.obj");
  fs::create_directories(path);
  expect_error(load_mesh(path), path, "not a regular file");
}

// --- the OBJ parser (ictinus/core/obj.hpp): strict, every error names its line -------

TEST(ObjReader, WhatCannotBeParsedIsNamedByItsLineNotDroppedAndRenumbered) {
  const std::string good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  const struct {
    const char* name;
    std::string text, expected;
  } cases[] = {
      {"nan.obj", "v 0 0 0\nv nan 1 0\nv 0 1 0\nf 1 2 3\n", "line 2: v nan 1 0: value 1 'nan' is not a finite number"},
      {"word.obj", "v 0 0 0\nv abc 1 0\nv 0 1 0\nf 1 2 3\n", "line 2: v abc 1 0: value 1 'abc' is not a number"},
      {"huge.obj", "v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "line 1: v 1e999 0 0: value 1 '1e999' is out of range"},
      {"suffix.obj", good + "f 1 3 4x\n", "line 5: f 1 3 4x: corner 3 '4x': '4x' is not an index"},
      {"zero.obj", good + "f 0 1 2\n", "line 5: f 0 1 2: corner 1 '0': index 0 (OBJ counts from 1)"},
      {"back.obj", good + "f -1 -2 -5\n", "corner 3 '-5': refers to vertex -5, and 4 are defined so far"},
      {"uv.obj", good + "vt 0 0\nf 1/1 2/2 3/1\n",
       "line 6: f 1/1 2/2 3/1: corner 2 '2/2': refers to texture coordinate 2"},
      {"short.obj", good + "v 1 2\nf 1 2 3\n", "line 5: v 1 2: 2 numbers, expected 3 to 7"},
      {"two.obj", good + "f 1 2\n", "line 5: f 1 2: a face needs 3 or more corners, it has 2"},
      {"slashes.obj", good + "vt 0 0\nvn 0 0 1\nf 1/1/1/1 2 3\n",
       "line 7: f 1/1/1/1 2 3: corner 1 '1/1/1/1': more than v/vt/vn"},
  };
  for (const auto& c : cases) {
    const fs::path path = temp_path(c.name);
    write_file(path, c.text);
    expect_error(load_mesh(path), path, c.expected);
  }
}

TEST(ObjReader, RelativeIndicesColoursContinuationsAndWhatIsNotAMeshAreRead) {
  const fs::path path = temp_path("rich.obj");
  write_file(path,
             "# a comment\nmtllib scene.mtl\no quad\ng side\ns 1\nusemtl stone\n"
             "v 0 0 0 1 0 0\nv 1 0 0 0 255 0\nv 1 1 0 0 0 1 \\\n\n"  // colours 0-1 and 0-255; a continued line
             "v 0 1 0 1 1 1 1\nvt 0 0\nvt 1 0 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
             "f -4/-4/-1 -3/-3/-1 -2/-2/-1 -1/-1/-1 # a quad by relative indices\n"
             "l 1 2\np 3\nvp 0.5\n");
  MeshLoadReport report;
  const Result<Mesh> mesh = load_mesh(path, {}, {}, &report);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->triangle_count(), 2u);
  EXPECT_EQ(mesh->vertex_count(), 4u);
  ASSERT_EQ(mesh->colors.size(), 4u);
  std::set<std::array<int, 3>> colours;  // linear, so only 0 and 1 survive exactly
  for (const vec4& c : mesh->colors)
    colours.insert({int(std::lround(c.x)), int(std::lround(c.y)), int(std::lround(c.z))});
  EXPECT_EQ(colours, (std::set<std::array<int, 3>>{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}));
  ASSERT_EQ(mesh->uvs.size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) {  // u, v flipped to v = 0 at the top, from the vertex's own corner
    const vec3 p = mesh->positions[v];
    EXPECT_EQ(mesh->uvs[v], vec2(p.x, 1.0f - p.y)) << v;
  }
  for (const vec3& n : mesh->normals) EXPECT_EQ(n, vec3(0, 0, 1));
}

TEST(ObjReader, StreamsRecordsWithTheirLinesAndCounts) {
  const fs::path path = temp_path("stream.obj");
  write_file(path, "v 0 0 0\n\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  auto reader = obj::Reader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  std::vector<std::pair<obj::Kind, std::uint64_t>> seen;
  obj::Record r;
  while (reader->next(r)) seen.emplace_back(r.kind, reader->line());
  EXPECT_FALSE(reader->failed());
  const std::vector<std::pair<obj::Kind, std::uint64_t>> expected{{obj::Kind::kVertex, 1},
                                                                  {obj::Kind::kVertex, 3},
                                                                  {obj::Kind::kVertex, 4},
                                                                  {obj::Kind::kNormal, 5},
                                                                  {obj::Kind::kFace, 6}};
  EXPECT_EQ(seen, expected);
  ASSERT_EQ(r.corners.size(), 3u);
  EXPECT_EQ(r.corners[2].vertex, 2);
  EXPECT_EQ(r.corners[2].texcoord, obj::Corner::kNone);
  EXPECT_EQ(r.corners[2].normal, 0);
  EXPECT_EQ(reader->vertices(), 3u);
  EXPECT_EQ(reader->faces(), 1u);
}

// --- the PLY parser (ictinus/core/ply.hpp), shared with the out-of-core scan ---------

// A PLY of a unit square split into a quad and a triangle fan corner (5 vertices,
// 2 faces: one quad, one triangle), with normals, uchar colours and s/t, written in
// `format` with optional extras: an unknown vertex float and list before the
// known ones, and an unknown element with a list property before the faces.
std::string square_ply(ply::Format format, bool extras) {
  const float positions[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 1.5f, 0}};
  const std::uint8_t colors[5][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}, {128, 128, 128}};
  const std::vector<std::vector<std::int32_t>> faces = {{0, 1, 2, 3}, {3, 2, 4}};
  const char* names[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  std::string out = std::string("ply\nformat ") + names[int(format)] + " 1.0\ncomment made by the test\n";
  out += "element vertex 5\n";
  if (extras) out += "property float quality\nproperty list uchar ushort neighbours\n";
  out +=
      "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float s\nproperty float t\n";
  if (extras) out += "element material 1\nproperty list uchar float shininess\nproperty uchar id\n";
  out += "element face 2\nproperty list uchar int vertex_indices\n";
  if (extras) out += "property uint flags\n";
  out += "end_header\n";
  auto put = [&](auto value) {
    if (format == ply::Format::kAscii) {
      std::ostringstream text;
      text << std::setprecision(9) << +value << ' ';  // 9 digits: every float reads back exactly
      out += text.str();
      return;
    }
    auto bytes = std::bit_cast<std::array<char, sizeof value>>(value);
    if ((format == ply::Format::kBinaryBigEndian) == (std::endian::native == std::endian::little))
      std::reverse(bytes.begin(), bytes.end());
    out.append(bytes.data(), bytes.size());
  };
  auto end_record = [&] {
    if (format == ply::Format::kAscii) out += '\n';
  };
  for (int v = 0; v < 5; ++v) {
    if (extras) {
      put(0.25f * float(v));
      put(std::uint8_t{2}), put(std::uint16_t(v)), put(std::uint16_t(v + 1));
    }
    for (float p : positions[v]) put(p);
    for (float n : {0.0f, 0.0f, 1.0f}) put(n);
    for (std::uint8_t c : colors[v]) put(c);
    put(positions[v][0]), put(positions[v][1] / 1.5f);
    end_record();
  }
  if (extras) {
    put(std::uint8_t{3}), put(0.5f), put(1.5f), put(2.5f), put(std::uint8_t{7});
    end_record();
  }
  for (const auto& face : faces) {
    put(static_cast<std::uint8_t>(face.size()));
    for (std::int32_t i : face) put(i);
    if (extras) put(std::uint32_t{0xabcd});
    end_record();
  }
  return out;
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.indices, b.indices);
}

TEST(Ply, AsciiAndBothBinaryOrdersLoadTheSameMesh) {
  std::vector<Mesh> meshes;
  for (ply::Format format : {ply::Format::kAscii, ply::Format::kBinaryLittleEndian, ply::Format::kBinaryBigEndian}) {
    const fs::path path = temp_path("square_" + std::to_string(int(format)) + ".ply");
    write_file(path, square_ply(format, false));
    MeshLoadReport report;
    const Result<Mesh> mesh = load_mesh(path, {}, {}, &report);
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    EXPECT_EQ(report.triangulated_polygons, 1u);
    EXPECT_FALSE(report.computed_normals);
    meshes.push_back(*mesh);
  }
  const Mesh& m = meshes[0];
  ASSERT_EQ(m.vertex_count(), 5u);
  EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 3, 2, 4}));  // the quad fanned from corner 0
  ASSERT_EQ(m.colors.size(), 5u);
  EXPECT_EQ(m.colors[0], vec4(1, 0, 0, 1));
  ASSERT_EQ(m.uvs.size(), 5u);
  EXPECT_EQ(m.uvs[2], vec2(1.0f, 1.0f - 1.0f / 1.5f));  // t runs up, v down
  for (std::size_t i = 1; i < meshes.size(); ++i) {
    SCOPED_TRACE(i);
    expect_same_mesh(meshes[i], m);
  }
}

TEST(Ply, UnknownElementsAndPropertiesAreReadPast) {
  for (ply::Format format : {ply::Format::kAscii, ply::Format::kBinaryLittleEndian, ply::Format::kBinaryBigEndian}) {
    SCOPED_TRACE(int(format));
    const fs::path plain = temp_path("plain.ply"), odd = temp_path("odd.ply");
    write_file(plain, square_ply(format, false));
    write_file(odd, square_ply(format, true));
    const Result<Mesh> a = load_mesh(plain), b = load_mesh(odd);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    expect_same_mesh(*b, *a);

    // The header as the parser sees it, and a walk that skips everything.
    auto reader = ply::Reader::open(odd);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    const ply::Header& header = reader->header();
    EXPECT_EQ(header.format, format);
    EXPECT_EQ(header.comments, std::vector<std::string>{"made by the test"});
    ASSERT_EQ(header.elements.size(), 3u);
    EXPECT_EQ(header.elements[1].name, "material");
    EXPECT_TRUE(header.elements[0].properties[1].list);
    EXPECT_EQ(header.elements[0].properties[1].type, ply::Type::kUInt16);
    std::size_t elements = 0;
    while (reader->next_element()) ++elements;
    EXPECT_EQ(elements, 3u);
    EXPECT_FALSE(reader->failed());
  }
}

TEST(Ply, TruncatedBinaryBodyIsOneErrorNamingTheFile) {
  const std::string bytes = square_ply(ply::Format::kBinaryBigEndian, true);
  const std::size_t body = bytes.find("end_header\n") + 11;
  for (std::size_t cut : {body + 10, body + 100, bytes.size() - 3}) {
    SCOPED_TRACE(cut);
    const fs::path path = temp_path("cut_body.ply");
    write_file(path, bytes.substr(0, cut));
    const Result<Mesh> mesh = load_mesh(path);
    expect_error(mesh, path, "truncated");
    if (!mesh.ok()) {
      EXPECT_EQ(mesh.error().message.find('\n'), std::string::npos);
    }
  }
  // The parser's own message: where the data ended.
  const fs::path path = temp_path("cut_body.ply");
  write_file(path, bytes.substr(0, body + 10));
  auto reader = ply::Reader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  while (reader->next_element()) {
  }
  ASSERT_TRUE(reader->truncated());
  EXPECT_NE(reader->error().message.find("cut_body.ply: truncated in vertex 0 of 5"), std::string::npos)
      << reader->error().message;
}

TEST(Ply, BadListsAreErrors) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  // An index past the vertices is named by the face that uses it, as before.
  const fs::path index = temp_path("list_index.ply");
  write_file(index, head + "3 0 1 7\n");
  expect_error(load_mesh(index), index, "face 0 refers to vertex 7, but there are 3 vertices");
  // A count past the data: the file ends inside the list.
  const fs::path count = temp_path("list_count.ply");
  write_file(count, head + "9 0 1 2\n");
  expect_error(load_mesh(count), count, "truncated");
  // A count that is no number.
  const fs::path word = temp_path("list_word.ply");
  write_file(word, head + "three 0 1 2\n");
  expect_error(load_mesh(word), word, "face 0 of 1 has an unreadable value 'three'");
}

TEST(MeshOps, ValidateNamesTheFirstProblem) {
  Mesh m = make_sphere(4, 4);
  EXPECT_TRUE(validate_mesh(m, "sphere").ok());
  m.uvs.resize(3);
  const Result<void> sizes = validate_mesh(m, "sphere");
  ASSERT_FALSE(sizes.ok());
  EXPECT_EQ(sizes.error().message.rfind("sphere: 3 uvs", 0), 0u) << sizes.error().message;
  m.uvs.clear();
  m.indices.push_back(0);
  EXPECT_FALSE(validate_mesh(m, "sphere").ok());
}

}  // namespace
}  // namespace ictinus
