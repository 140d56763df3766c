// Out-of-core packing: a mesh cut into several blocks packs to the same LOD 0 as the
// in-core build, stays watertight across the block cuts at every LOD, decodes, reads
// the same from ASCII and big-endian PLY, and fails cleanly on bad files.
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/out_of_core.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <tuple>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::pipeline;
using namespace ictinus::streaming;

namespace {

class OutOfCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ictinus_ooc_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A block size that cuts the mesh into about `blocks` blocks.
  static OutOfCoreOptions options_for(std::size_t triangles, std::size_t blocks) {
    OutOfCoreOptions o;
    o.cell_triangles = triangles / blocks + 1;
    o.build.lod_count = 4;
    o.build.cluster_triangles = 256;
    o.temp_directory = fs::temp_directory_path();
    return o;
  }

  fs::path dir_;
};

using PositionBits = std::array<std::uint32_t, 3>;
PositionBits bits(const vec3& p) {
  return {std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y), std::bit_cast<std::uint32_t>(p.z)};
}

// All clusters' LOD `lod` triangles merged by (bit-exact, decoded) position: the
// directed edge uses, keyed by the two position ids.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed_edges(const pb_geometry::ProgressiveMesh& pm, int lod,
                                                                      std::map<PositionBits, std::uint32_t>& ids) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const pb_geometry::Cluster& c : pm.clusters) {
    const pb_geometry::ClusterLod& l = c.lods[std::size_t(lod)];
    for (std::size_t i = 0; i < l.indices.size(); i += 3) {
      std::uint32_t t[3];
      for (int k = 0; k < 3; ++k)
        t[k] = ids.emplace(bits(l.fine[l.indices[i + k]].position), std::uint32_t(ids.size())).first->second;
      for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
    }
  }
  return edges;
}

std::size_t triangles_at(const pb_geometry::ProgressiveMesh& pm, int lod) {
  std::size_t n = 0;
  for (const pb_geometry::Cluster& c : pm.clusters) n += c.lods[std::size_t(lod)].indices.size() / 3;
  return n;
}

TEST(LockedVertices, SurviveEveryLodAtTheirPosition) {
  const Mesh mesh = pb_geometry::testing_meshes::icosphere(4);  // 5120 triangles, 2562 vertices
  std::vector<std::uint32_t> locked;  // a third of them: more than a quarter target would keep
  for (std::uint32_t v = 0; v < mesh.vertex_count(); v += 3) locked.push_back(v);
  pb_geometry::BuildOptions options{.lod_count = 4, .cluster_triangles = 512};
  auto free = pb_geometry::build_progressive_mesh(mesh, options);
  options.locked_vertices = locked;
  auto pinned = pb_geometry::build_progressive_mesh(mesh, options);
  ASSERT_TRUE(free && pinned) << (free ? pinned.error().message : free.error().message);
  std::vector<std::size_t> unlocked;  // distinct positions per LOD that are not locked
  for (int lod = 0; lod < 4; ++lod) {
    std::set<PositionBits> present_free, present;
    for (const auto& c : free->clusters)
      for (const auto& v : c.lods[std::size_t(lod)].fine) present_free.insert(bits(v.position));
    for (const auto& c : pinned->clusters)
      for (const auto& v : c.lods[std::size_t(lod)].fine) present.insert(bits(v.position));
    std::size_t missing_free = 0;
    for (std::uint32_t v : locked) {
      EXPECT_TRUE(present.count(bits(mesh.positions[v]))) << "locked vertex " << v << " gone at LOD " << lod;
      missing_free += !present_free.count(bits(mesh.positions[v]));
    }
    // Without the lock the same vertices do simplify away (the option is what keeps them).
    if (lod >= 2) {
      EXPECT_GT(missing_free, locked.size() / 2) << "LOD " << lod;
    }
    // The others still go by about a quarter per LOD (not all at once, not not at
    // all) while there are enough of them to round.
    unlocked.push_back(present.size() - locked.size());
    if (lod > 0 && unlocked[std::size_t(lod) - 1] >= 40) {
      const double ratio = double(unlocked.back()) / double(unlocked[std::size_t(lod) - 1]);
      EXPECT_GT(ratio, 0.15) << "LOD " << lod;
      EXPECT_LT(ratio, 0.35) << "LOD " << lod;
    }
  }
  const std::uint32_t bad = std::uint32_t(mesh.vertex_count());
  options.locked_vertices = std::span<const std::uint32_t>(&bad, 1);
  auto out_of_range = pb_geometry::build_progressive_mesh(mesh, options);
  ASSERT_FALSE(out_of_range);
  EXPECT_NE(out_of_range.error().message.find("locked vertices"), std::string::npos);
}

TEST_F(OutOfCoreTest, SeveralBlocksMatchInCoreAtLodZeroAndStayWatertight) {
  const Mesh mesh = pb_geometry::testing_meshes::icosphere(5);  // 20480 triangles, closed
  ASSERT_TRUE(save_mesh(dir_ / "sphere.ply", mesh));
  const OutOfCoreOptions options = options_for(mesh.triangle_count(), 6);
  auto report = pack_out_of_core(dir_ / "sphere.ply", dir_ / "ooc.ipb", options);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_GE(report->plan.cells, 4u);
  EXPECT_LE(report->plan.largest_cell, options.cell_triangles);
  EXPECT_GT(report->plan.cut_vertices, 0u);
  EXPECT_EQ(report->plan.input_triangles, 20480u);
  EXPECT_EQ(report->plan.input_vertices, 10242u);  // 10 * 4^5 + 2
  EXPECT_GT(report->peak_memory_bytes, 0u);

  // In core, same options.
  auto loaded = load_mesh(dir_ / "sphere.ply");
  ASSERT_TRUE(loaded);
  auto in_core = pb_geometry::build_progressive_mesh(*loaded, options.build);
  ASSERT_TRUE(in_core);

  auto package = Package::open(dir_ / "ooc.ipb");
  ASSERT_TRUE(package) << package.error().message;
  auto all = pipeline::read_mesh(*package);  // every cluster's every LOD decodes and passes the reader's checks
  ASSERT_TRUE(all) << all.error().message;
  ASSERT_TRUE(pipeline::read_cbh(*package));
  EXPECT_EQ(all->clusters.size(), report->clusters);
  EXPECT_EQ(triangles_at(*all, 0), triangles_at(*in_core, 0));
  EXPECT_EQ(triangles_at(*all, 0), 20480u);
  // The package's quantization grid is the whole input's (seams decode alike).
  EXPECT_EQ(package->info().bounds.min, loaded->bounds().min);
  EXPECT_EQ(package->info().bounds.max, loaded->bounds().max);

  for (int lod = 0; lod < 4; ++lod) {
    SCOPED_TRACE("LOD " + std::to_string(lod));
    if (lod > 0) {
      EXPECT_LT(triangles_at(*all, lod), triangles_at(*all, lod - 1)) << "no simplification";
    }
    EXPECT_EQ(triangles_at(*all, lod), report->lod_triangles[std::size_t(lod)]);
    // Closed input, closed output: every directed edge once, its reverse once.
    std::map<PositionBits, std::uint32_t> ids;
    const auto edges = directed_edges(*all, lod, ids);
    std::size_t open = 0, doubled = 0;
    for (const auto& [edge, uses] : edges) {
      doubled += uses != 1;
      open += !edges.count({edge.second, edge.first});
    }
    EXPECT_EQ(open, 0u) << "cracks";
    EXPECT_EQ(doubled, 0u) << "an edge used twice in one direction";
    // One normal per position across all clusters and blocks (no shading seam at the cuts).
    std::map<PositionBits, PositionBits> normal_of;
    std::size_t mismatched = 0;
    for (const auto& c : all->clusters)
      for (const auto& v : c.lods[std::size_t(lod)].fine) {
        const auto [it, inserted] = normal_of.emplace(bits(v.position), bits(v.normal));
        mismatched += !inserted && it->second != bits(v.normal);
      }
    EXPECT_EQ(mismatched, 0u) << "a vertex with two normals";
    // One coarse position (the parent it morphs to) per position: the two sides of a
    // seam morph alike, so no crack opens during a transition either.
    std::map<PositionBits, PositionBits> coarse_of;
    std::size_t morphs_apart = 0;
    for (const auto& c : all->clusters) {
      const auto& l = c.lods[std::size_t(lod)];
      for (std::size_t i = 0; i < l.fine.size(); ++i) {
        const auto [it, inserted] = coarse_of.emplace(bits(l.fine[i].position), bits(l.coarse[i].position));
        morphs_apart += !inserted && it->second != bits(l.coarse[i].position);
      }
    }
    EXPECT_EQ(morphs_apart, 0u) << "a vertex that morphs to two places";
  }

  // The seams simplify: the coarsest LOD is near the in-core build's, and far under
  // what the same cells give with their seams kept at full detail. (Cells of 3.4k
  // triangles are mostly seam: 1.3x here; the 5 % goal is for cells of 0.5M and
  // more, measured in docs/scale_out.md.)
  EXPECT_GT(report->plan.seam_collapses, report->plan.cut_vertices / 2);
  const std::size_t coarsest = triangles_at(*all, 3), in_core_coarsest = triangles_at(*in_core, 3);
  OutOfCoreOptions kept = options;
  kept.seams_simplify = false;
  auto full = pack_out_of_core(dir_ / "sphere.ply", dir_ / "kept.ipb", kept);
  ASSERT_TRUE(full) << full.error().message;
  const std::size_t kept_coarsest = full->lod_triangles.back();
  std::printf("coarsest LOD: in core %zu, seams simplified %zu, seams kept %zu\n", in_core_coarsest, coarsest,
              kept_coarsest);
  EXPECT_LE(double(coarsest), 1.35 * double(in_core_coarsest));
  EXPECT_GT(double(kept_coarsest), 3.0 * double(coarsest));
}

// The plan's cuts have no ears: a cut along the centroid grid is jagged, many a
// triangle with two edges on it and a tip its cell uses for nothing else (a chart
// corner in a textured cell, a cut vertex the seam must carry). The plan moves such
// a triangle into the cell of the tip's other triangles. In the package (clusters
// in cell order), no cut vertex is the tip of a cell's only triangle at it where
// the other cell has the rest.
TEST_F(OutOfCoreTest, CutsHaveNoEars) {
  // A grid of 81 x 81 quads in two cells: the cut at x = 0.5 runs through the
  // middle of a column of quads, where each row's vertex left of it has one
  // triangle right of it (centroids at 1/3 and 2/3 of a quad across).
  const Mesh mesh = pb_geometry::testing_meshes::uv_grid(81);
  ASSERT_TRUE(save_mesh(dir_ / "grid.ply", mesh));
  OutOfCoreOptions options = options_for(mesh.triangle_count(), 2);
  options.cell_triangles += options.cell_triangles / 10;  // room for the moves (two cells still)
  auto report = pack_out_of_core(dir_ / "grid.ply", dir_ / "ooc.ipb", options);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->plan.cells, 2u);
  auto package = Package::open(dir_ / "ooc.ipb");
  ASSERT_TRUE(package) << package.error().message;
  auto all = pipeline::read_mesh(*package);
  ASSERT_TRUE(all) << all.error().message;
  std::map<PositionBits, std::map<std::uint32_t, int>> uses;  // per position: triangles per cell
  std::size_t cluster = 0;
  for (std::uint32_t cell = 0; cell < report->cells.size(); ++cell)
    for (std::size_t k = 0; k < report->cells[cell].clusters; ++k, ++cluster) {
      const pb_geometry::ClusterLod& l = all->clusters[cluster].lods[0];
      for (std::uint32_t i : l.indices) ++uses[bits(l.fine[i].position)][cell];
    }
  ASSERT_EQ(cluster, all->clusters.size());
  // Away from the mesh border (where the second round's moves can leave one).
  std::size_t cut = 0, ears = 0;
  for (const auto& [p, cells] : uses) {
    cut += cells.size() > 1;
    const float y = std::bit_cast<float>(p[1]);
    if (cells.size() != 2 || y == 0.0f || y == 1.0f) continue;
    const int a = cells.begin()->second, b = cells.rbegin()->second;
    ears += (a == 1 && b >= 2) || (b == 1 && a >= 2);
  }
  std::printf("%zu cut vertices, %zu ears moved, %zu left\n", cut, report->plan.moved_ears, ears);
  EXPECT_EQ(cut, report->plan.cut_vertices);
  EXPECT_GE(report->plan.moved_ears, 80u) << "one per row of quads, the bottom one's and the top one's aside";
  EXPECT_EQ(ears, 0u);
}

// Textured out of core: each cell charts and bakes its clusters (marble over the
// whole scan's box), the merge builds the CBH atlas of the coarsest textures; the
// package has a texture for every cluster and stays watertight at every LOD.
TEST_F(OutOfCoreTest, TexturedCellsGiveATexturePerClusterTheAtlasAndNoCrack) {
  const Mesh mesh = pb_geometry::testing_meshes::icosphere(5);
  ASSERT_TRUE(save_mesh(dir_ / "sphere.ply", mesh));
  OutOfCoreOptions options = options_for(mesh.triangle_count(), 4);
  options.textures = true;
  options.material = pb_texture::MaterialSource::kMarble;
  options.charts.texture.texel_budget = 1 << 18;
  auto report = pack_out_of_core(dir_ / "sphere.ply", dir_ / "tex.ipb", options);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_GE(report->plan.cells, 3u);
  auto package = Package::open(dir_ / "tex.ipb");
  ASSERT_TRUE(package) << package.error().message;
  const PackageInfo& info = package->info();
  EXPECT_TRUE(info.has_textures);
  EXPECT_TRUE(info.has_uvs);
  EXPECT_GT(info.cbh_atlas_size, 0) << "no CBH atlas";
  for (const ClusterInfo& c : info.clusters) EXPECT_GT(c.texture_size, 0);
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
    ASSERT_TRUE(package->read_texture(c, info.lod_count - 1)) << "cluster " << c;
  ASSERT_TRUE(package->read_cbh_atlas());
  auto all = pipeline::read_mesh(*package);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(triangles_at(*all, 0), mesh.triangle_count());
  for (int lod = 0; lod < 4; ++lod) {
    std::map<PositionBits, std::uint32_t> ids;
    const auto edges = directed_edges(*all, lod, ids);
    std::size_t open = 0;
    for (const auto& [edge, uses] : edges) open += !edges.count({edge.second, edge.first});
    EXPECT_EQ(open, 0u) << "cracks at LOD " << lod;
  }
}

// A scan's usual flaws, across block cuts: fins on existing edges (non-manifold
// edges), a duplicate face and a bow-tie vertex are repaired in the blocks that
// hold them, said once, and packed; the faces the repair keeps are all there.
TEST_F(OutOfCoreTest, AMessyScanIsRepairedInItsBlocksWithOneWarning) {
  Mesh scan = pb_geometry::testing_meshes::icosphere(5);
  const auto n = static_cast<std::uint32_t>(scan.positions.size());
  scan.positions.insert(scan.positions.end(), {vec3(2, 2, 2), vec3(-2, 2, 2), vec3(3, 0, 0), vec3(3, 1, 0)});
  for (std::size_t t : {0u, 5000u, 12000u, 19000u}) {  // fins spread over the blocks
    const std::uint32_t a = scan.indices[3 * t], b = scan.indices[3 * t + 1];
    scan.indices.insert(scan.indices.end(), {a, b, t % 2 ? n : n + 1});
  }
  scan.indices.insert(scan.indices.end(), {scan.indices[30], scan.indices[31], scan.indices[32]});  // duplicate
  scan.indices.insert(scan.indices.end(), {scan.indices[3 * 9000], n + 2, n + 3});                  // bow tie
  scan.normals.clear();
  ASSERT_TRUE(save_mesh(dir_ / "scan.ply", scan));

  std::vector<std::string> warnings;
  Reporter reporter;
  reporter.log = [&](LogLevel level, std::string_view text) {
    if (level >= LogLevel::kWarning && text.find("repaired to a manifold") != std::string_view::npos)
      warnings.emplace_back(text);
  };
  const OutOfCoreOptions options = options_for(scan.triangle_count(), 6);
  auto report = pack_out_of_core(dir_ / "scan.ply", dir_ / "scan.ipb", options, reporter);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_GE(report->plan.cells, 4u);
  ASSERT_EQ(warnings.size(), 1u) << "one warning for all blocks";
  EXPECT_NE(warnings[0].find("scan.ply"), std::string::npos) << warnings[0];
  EXPECT_EQ(report->repaired.duplicate_triangles, 1u);
  EXPECT_GE(report->repaired.split_vertices, 4u) << "each fin's edge, and the bow tie";
  auto package = Package::open(dir_ / "scan.ipb");
  ASSERT_TRUE(package) << package.error().message;
  auto all = pipeline::read_mesh(*package);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(triangles_at(*all, 0), scan.triangle_count() - 1) << "only the duplicate is gone";
}

std::vector<char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// With one block nothing is cut or locked: the streamed build must be the in-core
// pack_scene (load_mesh, build_progressive_mesh, build_coarse_buffer, write_package), byte for byte.
TEST_F(OutOfCoreTest, OneBlockIsByteIdenticalToTheInCoreBuild) {
  const Mesh mesh = pb_geometry::testing_meshes::uv_grid(48);  // with UVs and an open border
  ASSERT_TRUE(save_mesh(dir_ / "grid.ply", mesh));
  OutOfCoreOptions options = options_for(mesh.triangle_count(), 1);
  auto report = pack_out_of_core(dir_ / "grid.ply", dir_ / "ooc.ipb", options);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->plan.cells, 1u);
  EXPECT_EQ(report->plan.cut_vertices, 0u);

  PackOptions in_core_options;
  in_core_options.build = options.build;
  in_core_options.quantize = options.write.quantize;
  auto in_core_report = pack_scene(dir_ / "grid.ply", dir_ / "in_core.ipb", in_core_options);
  ASSERT_TRUE(in_core_report) << in_core_report.error().message;
  EXPECT_FALSE(in_core_report->out_of_core);
  const auto in_core = bytes_of(dir_ / "in_core.ipb");
  ASSERT_GT(in_core.size(), 48u);
  EXPECT_TRUE(in_core == bytes_of(dir_ / "ooc.ipb")) << "one block packed differently from the in-core build";
}

TEST_F(OutOfCoreTest, OpenMeshWithUvsKeepsItsBorderOnlyAtTheBorder) {
  const Mesh mesh = pb_geometry::testing_meshes::uv_grid(64);  // 8192 triangles, border on the unit square
  ASSERT_TRUE(save_mesh(dir_ / "grid.ply", mesh));
  auto report = pack_out_of_core(dir_ / "grid.ply", dir_ / "grid.ipb", options_for(mesh.triangle_count(), 4));
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_GE(report->plan.cells, 3u);
  auto package = Package::open(dir_ / "grid.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_TRUE(package->info().has_uvs);
  auto all = pipeline::read_mesh(*package);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(triangles_at(*all, 0), 8192u);
  const float tolerance = 1e-5f;  // quantization of positions on the 21-bit grid
  for (int lod = 0; lod < 4; ++lod) {
    std::map<PositionBits, std::uint32_t> ids;
    const auto edges = directed_edges(*all, lod, ids);
    std::vector<vec3> positions(ids.size());
    for (const auto& [b, id] : ids) positions[id] = vec3(std::bit_cast<float>(b[0]), std::bit_cast<float>(b[1]), 0.0f);
    auto on_border = [&](std::uint32_t id) {
      const vec3 p = positions[id];
      return p.x < tolerance || p.x > 1.0f - tolerance || p.y < tolerance || p.y > 1.0f - tolerance;
    };
    std::size_t inner_open = 0;
    for (const auto& [edge, uses] : edges)
      if (!edges.count({edge.second, edge.first}) && !(on_border(edge.first) && on_border(edge.second))) ++inner_open;
    EXPECT_EQ(inner_open, 0u) << "a crack inside the grid at LOD " << lod;
  }
}

// Writes `mesh` (positions and faces only) as ASCII or big-endian binary PLY by hand,
// floats written so they read back bit-identically.
void write_ply(const fs::path& path, const Mesh& mesh, bool ascii) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat " << (ascii ? "ascii" : "binary_big_endian") << " 1.0\ncomment by hand\n"
      << "element vertex " << mesh.vertex_count() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangle_count() << "\nproperty list uchar int vertex_indices\nend_header\n";
  auto big = [&](auto value) {
    auto b = std::bit_cast<std::array<char, sizeof value>>(value);
    std::reverse(b.begin(), b.end());
    out.write(b.data(), b.size());
  };
  char line[128];
  for (const vec3& p : mesh.positions) {
    if (ascii) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x, p.y, p.z);
      out << line;
    } else {
      big(p.x), big(p.y), big(p.z);
    }
  }
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    if (ascii) {
      out << "3 " << mesh.indices[i] << ' ' << mesh.indices[i + 1] << ' ' << mesh.indices[i + 2] << '\n';
    } else {
      out.put(3);
      for (int k = 0; k < 3; ++k) big(std::int32_t(mesh.indices[i + std::size_t(k)]));
    }
  }
}

TEST_F(OutOfCoreTest, AsciiAndBigEndianPlyGiveTheSamePackage) {
  Mesh mesh = pb_geometry::testing_meshes::icosphere(4);
  mesh.normals.clear();  // positions only, as the hand-written files have
  ASSERT_TRUE(save_mesh(dir_ / "le.ply", mesh));
  write_ply(dir_ / "ascii.ply", mesh, true);
  write_ply(dir_ / "be.ply", mesh, false);
  const OutOfCoreOptions options = options_for(mesh.triangle_count(), 3);
  for (const char* name : {"le", "ascii", "be"}) {
    auto r = pack_out_of_core(dir_ / (std::string(name) + ".ply"), dir_ / (std::string(name) + ".ipb"), options);
    ASSERT_TRUE(r) << r.error().message;
  }
  const auto le = bytes_of(dir_ / "le.ipb");
  ASSERT_GT(le.size(), 48u);
  EXPECT_TRUE(le == bytes_of(dir_ / "ascii.ipb")) << "ASCII PLY packed differently";
  EXPECT_TRUE(le == bytes_of(dir_ / "be.ipb")) << "big-endian PLY packed differently";
}

// A ground of 80 x 80 quads over [0, 4]^2 (y = 0, facing up) with 6 x 6 spheres of
// radius 0.25 standing just above it: every vertex near a cell cut has occluders
// on the other side of it. No normals (both paths compute the area-weighted ones).
Mesh occluded_ground() {
  Mesh scene;
  const int n = 80;
  for (int z = 0; z <= n; ++z)
    for (int x = 0; x <= n; ++x) scene.positions.push_back({4.0f * float(x) / n, 0.0f, 4.0f * float(z) / n});
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x) {
      const std::uint32_t i = std::uint32_t(z * (n + 1) + x), r = i + 1, u = i + std::uint32_t(n + 1), ur = u + 1;
      scene.indices.insert(scene.indices.end(), {i, u, ur, i, ur, r});
    }
  const Mesh sphere = pb_geometry::testing_meshes::icosphere(2);
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) {
      const auto base = std::uint32_t(scene.positions.size());
      const vec3 centre(0.33f + 0.66f * float(i), 0.27f, 0.33f + 0.66f * float(j));
      for (const vec3& p : sphere.positions) scene.positions.push_back(centre + 0.25f * p);
      for (std::uint32_t v : sphere.indices) scene.indices.push_back(base + v);
    }
  return scene;
}

// Per LOD 0 vertex of a package (every cluster's, so a position two clusters share
// comes twice): its position and AO.
std::vector<std::pair<PositionBits, float>> lod0_ao(const fs::path& path) {
  std::vector<std::pair<PositionBits, float>> out;
  auto package = Package::open(path);
  EXPECT_TRUE(package) << package.error().message;
  if (!package) return out;
  EXPECT_TRUE(package->info().has_ambient) << path;
  auto all = pipeline::read_mesh(*package);
  EXPECT_TRUE(all) << all.error().message;
  if (!all) return out;
  for (const auto& c : all->clusters) {
    const auto& l = c.lods[0];
    EXPECT_EQ(l.ambient.size(), l.fine.size());
    for (std::size_t i = 0; i < l.fine.size() && i < l.ambient.size(); ++i)
      out.emplace_back(bits(l.fine[i].position), l.ambient[i].w);
  }
  return out;
}

// Bent normals out of core: each cell casts against its own triangles and its halo
// (the other cells' triangles within the rays' reach), so its AO is the in-core
// AO up to ray noise, near the cuts too; without the halo the vertices near a cut
// miss the occluders across it.
TEST_F(OutOfCoreTest, BentNormalsInCellsMatchTheInCoreBakeNearTheCutsToo) {
  const Mesh scene = occluded_ground();
  ASSERT_TRUE(save_mesh(dir_ / "scene.ply", scene));
  const int rays = 512;
  const float reach = 0.5f;
  PackOptions in_core;
  in_core.build.lod_count = 2;
  in_core.build.cluster_triangles = 256;
  in_core.quantize = false;  // AO as floats, positions bit-exact in both packages
  in_core.bent_normals = {.rays_per_vertex = rays, .seed = 7, .max_distance = reach};
  auto reference = pack_scene(dir_ / "scene.ply", dir_ / "in_core.ipb", in_core);
  ASSERT_TRUE(reference) << reference.error().message;
  std::map<PositionBits, float> expected;
  for (const auto& [p, ao] : lod0_ao(dir_ / "in_core.ipb")) expected.emplace(p, ao);
  ASSERT_EQ(expected.size(), scene.vertex_count());

  // Out of core by hand (the cells' partial packages say which cell holds a vertex).
  auto pack_cells = [&](const fs::path& work, bool halo, PlanReport& planned) {
    OutOfCoreOptions options = options_for(scene.triangle_count(), 5);
    options.build = in_core.build;
    options.write.quantize = false;
    options.bent_normals = in_core.bent_normals;
    options.ao_halo = halo;
    auto plan = plan_cells(dir_ / "scene.ply", work, options);
    ASSERT_TRUE(plan) << plan.error().message;
    planned = *plan;
    std::size_t halos = 0;
    for (std::uint32_t c = 0; c < plan->cells; ++c) {
      auto built = build_cell(work, c);
      ASSERT_TRUE(built) << built.error().message;
      halos += built->halo_triangles;
    }
    EXPECT_EQ(halos, plan->halo_triangles);
    auto merged = merge_cells(work, work / "out.ipb");
    ASSERT_TRUE(merged) << merged.error().message;
  };
  PlanReport with_halo, without_halo;
  pack_cells(dir_ / "work", true, with_halo);
  pack_cells(dir_ / "bare", false, without_halo);
  ASSERT_GE(with_halo.cells, 4u);
  EXPECT_GT(with_halo.halo_triangles, 0u);
  EXPECT_EQ(without_halo.halo_triangles, 0u);

  // Which cells hold each position, and the vertices within `reach` of another cell's.
  std::map<PositionBits, std::set<std::uint32_t>> cells_of;
  for (std::uint32_t c = 0; c < with_halo.cells; ++c) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "cell-%05u.ipb", c);
    for (const auto& [p, ao] : lod0_ao(dir_ / "work" / stem)) cells_of[p].insert(c);
  }
  ASSERT_EQ(cells_of.size(), scene.vertex_count());
  auto voxel = [&](const vec3& p) { return glm::ivec3(glm::floor(p / reach)); };
  auto key = [](glm::ivec3 v) { return std::tuple(v.x, v.y, v.z); };
  std::map<std::tuple<int, int, int>, std::vector<std::pair<vec3, std::uint32_t>>> voxels;
  auto position = [](const PositionBits& b) {
    return vec3(std::bit_cast<float>(b[0]), std::bit_cast<float>(b[1]), std::bit_cast<float>(b[2]));
  };
  for (const auto& [b, cells] : cells_of)
    for (std::uint32_t c : cells) voxels[key(voxel(position(b)))].push_back({position(b), c});
  std::set<PositionBits> near_cut;
  for (const auto& [b, cells] : cells_of) {
    const vec3 p = position(b);
    const glm::ivec3 v = voxel(p);
    bool near = cells.size() > 1;
    for (int dz = -1; dz <= 1 && !near; ++dz)
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          auto it = voxels.find(key(v + glm::ivec3(dx, dy, dz)));
          if (it == voxels.end()) continue;
          for (const auto& [q, c] : it->second)
            if (!cells.count(c) && glm::distance(p, q) <= reach) {
              near = true;
              break;
            }
        }
    if (near) near_cut.insert(b);
  }
  ASSERT_GT(near_cut.size(), scene.vertex_count() / 10) << "the cuts must matter";

  // Mean |AO out of core - AO in core|, over all vertices and over those near a cut.
  struct Error {
    double all = 0.0, near = 0.0;
  };
  auto error_of = [&](const fs::path& package) {
    double sum = 0.0, near_sum = 0.0;
    std::size_t count = 0, near_count = 0;
    for (const auto& [p, ao] : lod0_ao(package)) {
      auto it = expected.find(p);
      EXPECT_NE(it, expected.end());
      if (it == expected.end()) continue;
      const double e = std::abs(double(ao) - double(it->second));
      sum += e, ++count;
      if (near_cut.count(p)) near_sum += e, ++near_count;
    }
    return Error{sum / double(std::max<std::size_t>(count, 1)),
                 near_sum / double(std::max<std::size_t>(near_count, 1))};
  };
  const Error halo = error_of(dir_ / "work" / "out.ipb"), bare = error_of(dir_ / "bare" / "out.ipb");
  // A cut vertex is baked in each of its cells, with the same rays (seeded by its id
  // in the plan) against the same triangles within reach: one AO per position.
  std::map<PositionBits, float> first;
  std::size_t two_values = 0;
  for (const auto& [p, ao] : lod0_ao(dir_ / "work" / "out.ipb")) {
    const auto [it, inserted] = first.emplace(p, ao);
    two_values += !inserted && it->second != ao;
  }
  EXPECT_EQ(two_values, 0u) << "a vertex with two AO values";
  // Two estimates of one AO by N independent rays differ by about 0.5 / sqrt(N) at
  // most (binomial noise at AO = 0.5, before stratification): the bound.
  const double bound = 0.5 / std::sqrt(double(rays));
  std::printf(
      "AO out of core vs in core, mean |difference|: all %.5f, near cuts %.5f (%zu of %zu vertices); "
      "without the halo %.5f, near cuts %.5f; bound %.4f; halo %zu triangles for %zu\n",
      halo.all, halo.near, near_cut.size(), scene.vertex_count(), bare.all, bare.near, bound, with_halo.halo_triangles,
      with_halo.input_triangles);
  EXPECT_LT(halo.all, bound);
  EXPECT_LT(halo.near, bound);
  // The control: the same cells without their halos are clearly off near the cuts.
  EXPECT_GT(bare.near, 2.0 * bound);
  EXPECT_GT(bare.near, 5.0 * halo.near);
}

// The mean of every cluster's LOD 0 AO texture (texels in [0, 1]).
double mean_ao_texel(const fs::path& path) {
  auto package = Package::open(path);
  EXPECT_TRUE(package) << package.error().message;
  if (!package) return -1.0;
  EXPECT_GT(package->info().occlusion_channels, 0) << path;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::uint32_t c = 0; c < package->info().clusters.size(); ++c) {
    auto texture = package->read_texture(c, 0);
    EXPECT_TRUE(texture) << texture.error().message;
    if (!texture) continue;
    EXPECT_FALSE(texture->occlusion.pixels.empty()) << "cluster " << c;
    for (std::uint8_t v : texture->occlusion.pixels) sum += v / 255.0, ++count;
  }
  return sum / double(std::max<std::size_t>(count, 1));
}

// AO textures out of core: each cell's texels cast against the cell and its halo.
// The charts differ from the in-core build's, so the texels do too; their mean
// (about the surface's mean AO) matches, and without the halo it is clearly higher.
TEST_F(OutOfCoreTest, AoTexturesInCellsSeeTheOccludersAcrossTheCuts) {
  const Mesh scene = occluded_ground();
  ASSERT_TRUE(save_mesh(dir_ / "scene.ply", scene));
  PackOptions in_core;
  in_core.build.lod_count = 2;
  in_core.build.cluster_triangles = 256;
  in_core.textures = true;
  in_core.texture_package = false;
  in_core.material = pb_texture::MaterialSource::kMarble;
  in_core.charts.texture.texel_budget = 1 << 16;
  in_core.ao_texture_rays = 64;
  in_core.bent_normals.max_distance = 0.5f;
  auto reference = pack_scene(dir_ / "scene.ply", dir_ / "in_core.ipb", in_core);
  ASSERT_TRUE(reference) << reference.error().message;
  const double expected = mean_ao_texel(dir_ / "in_core.ipb");

  PackOptions out_of_core = in_core;
  out_of_core.max_memory_bytes = std::uint64_t{1500} << 20;
  out_of_core.cell_triangles = scene.triangle_count() / 5 + 1;
  auto packed = pack_scene(dir_ / "scene.ply", dir_ / "ooc.ipb", out_of_core);
  ASSERT_TRUE(packed) << packed.error().message;
  ASSERT_TRUE(packed->out_of_core);
  ASSERT_GE(packed->out_of_core_report.plan.cells, 4u);
  const double halo = mean_ao_texel(dir_ / "ooc.ipb");
  OutOfCoreOptions bare = out_of_core_options(out_of_core);
  bare.ao_halo = false;
  bare.temp_directory = dir_;
  ASSERT_TRUE(pack_out_of_core(dir_ / "scene.ply", dir_ / "bare.ipb", bare));
  const double without = mean_ao_texel(dir_ / "bare.ipb");
  std::printf("mean AO texel: in core %.4f, out of core %.4f, without the halo %.4f\n", expected, halo, without);
  EXPECT_LT(std::abs(halo - expected), 0.01);
  EXPECT_GT(without - expected, 0.02);

  // Out of core, AO needs the rays' reach bounded: one line naming the option.
  out_of_core.bent_normals.max_distance = 0.0f;
  auto unbounded = pack_scene(dir_ / "scene.ply", dir_ / "no.ipb", out_of_core);
  ASSERT_FALSE(unbounded);
  EXPECT_NE(unbounded.error().message.find("max_distance"), std::string::npos) << unbounded.error().message;
  EXPECT_EQ(unbounded.error().message.find('\n'), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "no.ipb"));
}

// Runs pack_out_of_core on `path` and returns its error message ("" on success).
std::string error_of(const fs::path& path, const fs::path& out) {
  OutOfCoreOptions options;
  options.build.cluster_triangles = 64;
  auto r = pack_out_of_core(path, out, options);
  return r ? std::string() : r.error().message;
}

TEST_F(OutOfCoreTest, BadFilesGiveOneClearError) {
  const std::string missing = error_of(dir_ / "nope.ply", dir_ / "a.ipb");
  EXPECT_NE(missing.find("nope.ply"), std::string::npos) << missing;
  EXPECT_NE(missing.find("no such file"), std::string::npos) << missing;

  const Mesh mesh = pb_geometry::testing_meshes::icosphere(2);
  ASSERT_TRUE(save_mesh(dir_ / "whole.ply", mesh));
  auto bytes = bytes_of(dir_ / "whole.ply");
  for (const std::size_t cut : {bytes.size() - 5, bytes.size() / 2, std::size_t(40)}) {
    std::ofstream(dir_ / "cut.ply", std::ios::binary).write(bytes.data(), std::streamsize(cut));
    const std::string e = error_of(dir_ / "cut.ply", dir_ / "a.ipb");
    EXPECT_NE(e.find("cut.ply"), std::string::npos) << e;
    EXPECT_NE(e.find("truncated"), std::string::npos) << "cut at " << cut << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }

  {
    std::ofstream out(dir_ / "nan.ply");
    out << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0\n1 0 0\n0 1 0\n0 0 nan\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
  }
  const std::string nan = error_of(dir_ / "nan.ply", dir_ / "a.ipb");
  EXPECT_NE(nan.find("nan.ply"), std::string::npos) << nan;
  EXPECT_NE(nan.find("vertex 3 has a non-finite coordinate"), std::string::npos) << nan;

  {
    std::ofstream out(dir_ / "index.ply");
    out << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  }
  const std::string index = error_of(dir_ / "index.ply", dir_ / "a.ipb");
  EXPECT_NE(index.find("index.ply: face 0 refers to vertex 7, but there are 3 vertices"), std::string::npos) << index;

  std::ofstream(dir_ / "text.ply") << "solid not a ply\n";
  const std::string text = error_of(dir_ / "text.ply", dir_ / "a.ipb");
  EXPECT_NE(text.find("text.ply: not a PLY file"), std::string::npos) << text;

  // A budget that cannot hold one block.
  OutOfCoreOptions tiny;
  tiny.max_memory_bytes = 1 << 20;
  auto small = pack_out_of_core(dir_ / "whole.ply", dir_ / "a.ipb", tiny);
  ASSERT_FALSE(small);
  EXPECT_NE(small.error().message.find("budget"), std::string::npos) << small.error().message;
  EXPECT_NE(small.error().message.find("whole.ply"), std::string::npos) << small.error().message;
}

}  // namespace
