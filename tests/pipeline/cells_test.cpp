// The out-of-core pack as three steps over a work folder (plan_cells, build_cell,
// merge_cells): the package is the same bytes whatever the number of jobs and the
// order the cells are built in; a cell run twice changes nothing, a cell that did
// not finish is never merged; a damaged or foreign cell, a plan of another version
// and a cell past the last are named; every streamed format packs alike.
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pipeline/out_of_core.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <fstream>
#include <iterator>
#include <set>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::pipeline;

namespace {

std::vector<char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

fs::path cell_path(const fs::path& work, int cell, const char* extension) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "cell-%05d", cell);
  return work / (std::string(stem) + extension);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class Cells : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ictinus_cells_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    mesh_ = pb_geometry::testing_meshes::icosphere(5);  // 20480 triangles, closed
    ASSERT_TRUE(save_mesh(dir_ / "sphere.ply", mesh_));
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Cells of about a sixth of the sphere.
  OutOfCoreOptions options(int jobs = 1) const {
    OutOfCoreOptions o;
    o.cell_triangles = mesh_.triangle_count() / 6 + 1;
    o.jobs = jobs;
    o.build.lod_count = 4;
    o.build.cluster_triangles = 256;
    o.build.threads = 1;
    o.temp_directory = dir_;
    return o;
  }

  // A plan of the sphere in `work`, all its cells built, merged to `out`: the package's bytes.
  std::vector<char> plan_build_merge(const fs::path& work, const fs::path& out) {
    auto planned = plan_cells(dir_ / "sphere.ply", work, options());
    EXPECT_TRUE(planned) << planned.error().message;
    if (!planned) return {};
    for (std::uint32_t c = 0; c < planned->cells; ++c) {
      auto built = build_cell(work, c, 1);
      EXPECT_TRUE(built) << built.error().message;
    }
    auto merged = merge_cells(work, out);
    EXPECT_TRUE(merged) << merged.error().message;
    return bytes_of(out);
  }

  fs::path dir_;
  Mesh mesh_;
};

TEST_F(Cells, ThePackageIsTheSameBytesWhateverTheJobsAndTheOrderOfTheCells) {
  auto one = pack_out_of_core(dir_ / "sphere.ply", dir_ / "one.ipb", options(1));
  ASSERT_TRUE(one) << one.error().message;
  ASSERT_GE(one->plan.cells, 5u);
  EXPECT_EQ(one->jobs, 1);
  auto three = pack_out_of_core(dir_ / "sphere.ply", dir_ / "three.ipb", options(3));
  ASSERT_TRUE(three) << three.error().message;
  EXPECT_EQ(three->jobs, 3) << "the default budget holds three of these cells";
  const auto expected = bytes_of(dir_ / "one.ipb");
  ASSERT_GT(expected.size(), 1000u);
  EXPECT_TRUE(expected == bytes_of(dir_ / "three.ipb")) << "3 jobs packed differently from 1";
  EXPECT_EQ(three->cells.size(), one->plan.cells);
  EXPECT_GT(three->peak_memory_bytes, 0u);

  // By hand, the cells built last to first.
  const fs::path work = dir_ / "work";
  auto planned = plan_cells(dir_ / "sphere.ply", work, options());
  ASSERT_TRUE(planned) << planned.error().message;
  for (std::uint32_t c = planned->cells; c-- > 0;) ASSERT_TRUE(build_cell(work, c, 1));
  auto merged = merge_cells(work, dir_ / "by_hand.ipb");
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_TRUE(expected == bytes_of(dir_ / "by_hand.ipb")) << "cells built in another order packed differently";

  // The merged report has the in-core report's per-cluster figures, matching the package.
  auto package = streaming::Package::open(dir_ / "by_hand.ipb");
  ASSERT_TRUE(package) << package.error().message;
  ASSERT_EQ(merged->build.clusters.size(), package->info().clusters.size());
  std::size_t lod0 = 0;
  for (const auto& c : merged->build.clusters) lod0 += c.lods.front().triangles;
  EXPECT_EQ(lod0, mesh_.triangle_count());
  EXPECT_EQ(merged->lod_triangles.front(), mesh_.triangle_count());
}

// A driver settles the seams itself (settle_cells, then build_cell on the cells it
// lists, as ictinus-pack --slurm does with array jobs): the cells listed are the
// ones the merge would build again, and the package is the one-command pack's.
TEST_F(Cells, SettleCellsListsTheCellsTheMergeWouldBuildAgain) {
  auto packed = pack_out_of_core(dir_ / "sphere.ply", dir_ / "one.ipb", options());
  ASSERT_TRUE(packed) << packed.error().message;
  ASSERT_GE(packed->seam_rounds, 1) << "the sphere's seams no longer need settling: pick a mesh that does";

  const fs::path work = dir_ / "work", copy = dir_ / "copy";
  auto planned = plan_cells(dir_ / "sphere.ply", work, options());
  ASSERT_TRUE(planned) << planned.error().message;
  for (std::uint32_t c = 0; c < planned->cells; ++c) ASSERT_TRUE(build_cell(work, c, 1));
  fs::copy(work, copy, fs::copy_options::recursive);

  // By rounds: every cell listed built again, until none is.
  std::set<std::uint32_t> rebuilt;
  int rounds = 0;
  std::size_t exceptions = 0;
  for (;; ++rounds) {
    ASSERT_LT(rounds, 10) << "settling does not end";
    auto settled = settle_cells(work);
    ASSERT_TRUE(settled) << settled.error().message;
    if (settled->rebuild.empty()) {
      EXPECT_EQ(settled->fixed, 0u);
      exceptions = settled->exceptions;
      break;
    }
    EXPECT_GT(settled->fixed, 0u);
    EXPECT_TRUE(std::is_sorted(settled->rebuild.begin(), settled->rebuild.end()));
    // Asked again before the cells are built: the same cells, nothing more fixed.
    auto again = settle_cells(work);
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(again->rebuild, settled->rebuild);
    EXPECT_EQ(again->fixed, 0u);
    for (std::uint32_t c : settled->rebuild) {
      ASSERT_TRUE(build_cell(work, c, 1));
      rebuilt.insert(c);
    }
  }
  EXPECT_EQ(rounds, packed->seam_rounds);
  EXPECT_EQ(exceptions, packed->seam_exceptions);
  EXPECT_FALSE(rebuilt.empty());

  // The merge of the copy settles by itself: it builds again exactly those cells
  // (a cell's partial package is written only when it is built).
  std::vector<fs::file_time_type> written;
  for (std::uint32_t c = 0; c < planned->cells; ++c)
    written.push_back(fs::last_write_time(cell_path(copy, int(c), ".ipb")));
  auto merged_copy = merge_cells(copy, dir_ / "copy.ipb");
  ASSERT_TRUE(merged_copy) << merged_copy.error().message;
  EXPECT_EQ(merged_copy->seam_rounds, rounds);
  std::set<std::uint32_t> merge_rebuilt;
  for (std::uint32_t c = 0; c < planned->cells; ++c)
    if (fs::last_write_time(cell_path(copy, int(c), ".ipb")) != written[c]) merge_rebuilt.insert(c);
  EXPECT_EQ(merge_rebuilt, rebuilt);

  // Settled beforehand, the merge has nothing left to do and gives the same bytes.
  auto merged = merge_cells(work, dir_ / "settled.ipb");
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_EQ(merged->seam_rounds, 0);
  EXPECT_EQ(merged->seam_exceptions, packed->seam_exceptions);
  const auto expected = bytes_of(dir_ / "one.ipb");
  EXPECT_TRUE(bytes_of(dir_ / "settled.ipb") == expected) << "settled by settle_cells packed differently";
  EXPECT_TRUE(bytes_of(dir_ / "copy.ipb") == expected) << "settled by the merge packed differently";
}

// A textured cell that settling builds again reuses the charts it made the first
// time (WORK/cell-NNNNN.charts, not written again) and packs the same bytes as a
// cell that charts again.
TEST_F(Cells, ATexturedCellBuiltAgainReusesItsChartsAndPacksTheSameBytes) {
  OutOfCoreOptions textured = options();
  textured.textures = true;
  textured.material = pb_texture::MaterialSource::kMarble;
  textured.charts.texture.texel_budget = 1 << 18;
  const fs::path work = dir_ / "work", fresh = dir_ / "fresh";
  auto planned = plan_cells(dir_ / "sphere.ply", work, textured);
  ASSERT_TRUE(planned) << planned.error().message;
  std::size_t pinned = 0;
  for (std::uint32_t c = 0; c < planned->cells; ++c) {
    auto built = build_cell(work, c, 1);
    ASSERT_TRUE(built) << built.error().message;
    // Sorted, as settling looks them up.
    EXPECT_TRUE(std::is_sorted(built->refused.begin(), built->refused.end())) << "cell " << c;
    EXPECT_TRUE(std::is_sorted(built->pinned.begin(), built->pinned.end())) << "cell " << c;
    pinned += built->pinned.size();
  }
  EXPECT_GT(pinned, 0u) << "no chart corner on a seam";
  fs::copy(work, fresh, fs::copy_options::recursive);
  for (std::uint32_t c = 0; c < planned->cells; ++c) fs::remove(cell_path(fresh, int(c), ".charts"));
  auto settled = settle_cells(work);
  ASSERT_TRUE(settled) << settled.error().message;
  ASSERT_FALSE(settled->rebuild.empty()) << "the seams need no settling: pick a mesh whose do";
  std::vector<fs::file_time_type> charted;
  for (std::uint32_t c = 0; c < planned->cells; ++c) {
    ASSERT_TRUE(fs::exists(cell_path(work, int(c), ".charts"))) << "cell " << c;
    charted.push_back(fs::last_write_time(cell_path(work, int(c), ".charts")));
  }
  auto kept = merge_cells(work, dir_ / "kept.ipb");
  ASSERT_TRUE(kept) << kept.error().message;
  auto again = merge_cells(fresh, dir_ / "again.ipb");
  ASSERT_TRUE(again) << again.error().message;
  for (std::uint32_t c = 0; c < planned->cells; ++c)
    EXPECT_EQ(fs::last_write_time(cell_path(work, int(c), ".charts")), charted[c]) << "cell " << c << " charted again";
  EXPECT_TRUE(bytes_of(dir_ / "kept.ipb") == bytes_of(dir_ / "again.ipb"));
}

TEST_F(Cells, ACellRunTwiceChangesNothingAndOneThatDidNotFinishIsNeverMerged) {
  const fs::path work = dir_ / "work";
  const auto expected = plan_build_merge(work, dir_ / "a.ipb");
  ASSERT_FALSE(expected.empty());

  // Run again, a complete cell is left as it is.
  const auto partial = bytes_of(cell_path(work, 2, ".ipb"));
  const auto written = fs::last_write_time(cell_path(work, 2, ".ipb"));
  ASSERT_TRUE(build_cell(work, 2, 1));
  EXPECT_EQ(fs::last_write_time(cell_path(work, 2, ".ipb")), written);

  // Killed before its report (the last thing a cell writes), with a temporary left.
  fs::remove(cell_path(work, 2, ".json"));
  write_bytes(work / "cell-00002.tmp-999999.ipb", {'x'});
  auto refused = merge_cells(work, dir_ / "b.ipb");
  ASSERT_FALSE(refused);
  const std::string& message = refused.error().message;
  EXPECT_TRUE(contains(message, "cell 2 is not built")) << message;
  EXPECT_TRUE(contains(message, "ictinus-pack cell " + work.string() + " 2")) << message;
  EXPECT_FALSE(fs::exists(dir_ / "b.ipb")) << "nothing at the output on error";

  // Run again, the cell writes the same bytes, and the merge the same package.
  ASSERT_TRUE(build_cell(work, 2, 1));
  EXPECT_TRUE(bytes_of(cell_path(work, 2, ".ipb")) == partial) << "a cell built twice differs";
  ASSERT_TRUE(merge_cells(work, dir_ / "b.ipb"));
  EXPECT_TRUE(bytes_of(dir_ / "b.ipb") == expected);
}

TEST_F(Cells, MergeNamesADamagedOrForeignCellAndWritesNothing) {
  const fs::path work = dir_ / "work";
  ASSERT_FALSE(plan_build_merge(work, dir_ / "a.ipb").empty());
  const fs::path out = dir_ / "out.ipb";

  // A byte flipped inside a chunk of cell 1's partial package.
  const fs::path one = cell_path(work, 1, ".ipb");
  const auto good = bytes_of(one);
  auto flipped = good;
  flipped[flipped.size() / 3] ^= 0x40;
  write_bytes(one, flipped);
  auto damaged = merge_cells(work, out);
  ASSERT_FALSE(damaged);
  EXPECT_TRUE(contains(damaged.error().message, one.string())) << damaged.error().message;
  EXPECT_TRUE(contains(damaged.error().message, "checksum mismatch")) << damaged.error().message;
  EXPECT_TRUE(contains(damaged.error().message, "ictinus-pack cell")) << damaged.error().message;
  EXPECT_FALSE(fs::exists(out));
  write_bytes(one, good);

  // Cut short.
  const fs::path three = cell_path(work, 3, ".ipb");
  auto cut = bytes_of(three);
  cut.resize(cut.size() - 100);
  write_bytes(three, cut);
  auto short_cell = merge_cells(work, out);
  ASSERT_FALSE(short_cell);
  EXPECT_TRUE(contains(short_cell.error().message, three.string())) << short_cell.error().message;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(build_cell(work, 3, 1)) << "a damaged cell is not complete: built again";
  EXPECT_EQ(bytes_of(three).size(), cut.size() + 100);

  // Cell 0 of another plan (other cells) copied in.
  const fs::path other = dir_ / "other";
  OutOfCoreOptions o = options();
  o.cell_triangles = mesh_.triangle_count() / 2 + 1;
  ASSERT_TRUE(plan_cells(dir_ / "sphere.ply", other, o));
  ASSERT_TRUE(build_cell(other, 0, 1));
  for (const char* extension : {".ipb", ".coarse", ".json"})
    fs::copy_file(cell_path(other, 0, extension), cell_path(work, 0, extension), fs::copy_options::overwrite_existing);
  auto foreign = merge_cells(work, out);
  ASSERT_FALSE(foreign);
  EXPECT_TRUE(contains(foreign.error().message, "another plan")) << foreign.error().message;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cells, APlanOfAnotherVersionACellPastTheLastAndNoPlanAreNamed) {
  const fs::path work = dir_ / "work";
  auto planned = plan_cells(dir_ / "sphere.ply", work, options());
  ASSERT_TRUE(planned) << planned.error().message;

  auto past = build_cell(work, std::uint32_t(planned->cells), 1);
  ASSERT_FALSE(past);
  EXPECT_TRUE(contains(past.error().message, "cell " + std::to_string(planned->cells) + ": the plan has " +
                                                 std::to_string(planned->cells) + " cells, 0 to " +
                                                 std::to_string(planned->cells - 1)))
      << past.error().message;

  auto none = build_cell(dir_ / "empty", 0, 1);
  ASSERT_FALSE(none);
  EXPECT_TRUE(contains(none.error().message, "no plan.json")) << none.error().message;

  const fs::path plan = work / "plan.json";
  const auto text = bytes_of(plan);
  std::string edited(text.begin(), text.end());
  const std::size_t at = edited.find("\"version\": ");
  ASSERT_NE(at, std::string::npos) << edited.substr(0, 200);
  edited.replace(at, edited.find_first_not_of("0123456789", at + 11) - at, "\"version\": 9");
  write_bytes(plan, {edited.begin(), edited.end()});
  auto version = build_cell(work, 0, 1);
  ASSERT_FALSE(version);
  EXPECT_TRUE(contains(version.error().message, "format version 9")) << version.error().message;
  EXPECT_TRUE(contains(version.error().message, "plan again")) << version.error().message;

  // The same version, a figure edited: the digest says so.
  edited = std::string(text.begin(), text.end());
  const std::size_t lods = edited.find("\"lod_count\": 4");
  ASSERT_NE(lods, std::string::npos);
  edited.replace(lods, 14, "\"lod_count\": 3");
  write_bytes(plan, {edited.begin(), edited.end()});
  auto digest = build_cell(work, 0, 1);
  ASSERT_FALSE(digest);
  EXPECT_TRUE(contains(digest.error().message, "digest mismatch")) << digest.error().message;
}

TEST_F(Cells, PlyObjAndOffPackToTheSameBytes) {
  Mesh mesh = pb_geometry::testing_meshes::icosphere(4);
  mesh.normals.clear();  // positions only: what all three formats carry alike
  for (const char* name : {"s.ply", "s.obj", "s.off"}) ASSERT_TRUE(save_mesh(dir_ / name, mesh));
  std::vector<char> first;
  for (const char* name : {"s.ply", "s.obj", "s.off"}) {
    const fs::path out = dir_ / (std::string(name) + ".ipb");
    auto packed = pack_out_of_core(dir_ / name, out, options());
    ASSERT_TRUE(packed) << packed.error().message;
    EXPECT_GE(packed->plan.cells, 2u);
    EXPECT_EQ(packed->plan.input_triangles, mesh.triangle_count()) << name;
    if (first.empty())
      first = bytes_of(out);
    else
      EXPECT_TRUE(bytes_of(out) == first) << name << " packed differently from the PLY";
  }
}

// The plan holds no table over the whole scan: its passes work in vertex and
// triangle ranges sized by the budget. A budget of 256 KB gives ranges of 1024
// vertices (the sphere has 10242) and about 3300 corners: the cells must be the
// same bytes as from one range. The OBJ names a UV per corner ("f v/vt"), each a
// vertex of its own until welding finds them the same as their vertex's others.
TEST_F(Cells, ThePlanIsTheSameBytesWhateverTheMemoryItsPassesHave) {
  {
    std::ofstream obj(dir_ / "sphere.obj");
    for (const vec3& p : mesh_.positions) obj << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (const vec3& p : mesh_.positions) obj << "vt " << 0.5f + 0.5f * p.x << ' ' << 0.5f + 0.5f * p.z << '\n';
    for (std::size_t t = 0; t < mesh_.indices.size(); t += 3) {
      obj << 'f';
      for (int k = 0; k < 3; ++k) obj << ' ' << mesh_.indices[t + k] + 1 << '/' << mesh_.indices[t + k] + 1;
      obj << '\n';
    }
  }
  for (const char* input : {"sphere.ply", "sphere.obj"}) {
    OutOfCoreOptions small = options(), large = options();
    small.max_memory_bytes = 256 << 10;
    large.max_memory_bytes = std::uint64_t{1} << 30;
    auto a = plan_cells(dir_ / input, dir_ / "small", small);
    auto b = plan_cells(dir_ / input, dir_ / "large", large);
    ASSERT_TRUE(a) << a.error().message;
    ASSERT_TRUE(b) << b.error().message;
    EXPECT_EQ(a->input_vertices, mesh_.vertex_count()) << input;
    EXPECT_EQ(a->input_triangles, mesh_.triangle_count()) << input;
    EXPECT_EQ(a->cut_vertices, b->cut_vertices) << input;
    EXPECT_GT(a->cut_vertices, 0u) << input;
    ASSERT_EQ(a->cells, b->cells) << input;
    for (std::uint32_t c = 0; c < a->cells; ++c)
      EXPECT_TRUE(bytes_of(cell_path(dir_ / "small", int(c), ".mesh")) ==
                  bytes_of(cell_path(dir_ / "large", int(c), ".mesh")))
          << input << ": cell " << c << " differs";
    EXPECT_TRUE(bytes_of(dir_ / "small" / "seams.bin") == bytes_of(dir_ / "large" / "seams.bin")) << input;
  }
}

// A flat grid of n x n quads as PLY tristrips, one strip per row joined by -1, or
// (`joined`) one strip for all rows stitched with repeated indices (the joining
// triangles are degenerate, the way strippers emit them).
void write_tristrip_grid(const fs::path& path, int n, bool joined) {
  std::vector<int> strip;
  auto at = [n](int row, int column) { return row * (n + 1) + column; };
  for (int row = 0; row < n; ++row) {
    if (row > 0 && !joined) strip.push_back(-1);
    if (row > 0 && joined) strip.push_back(at(row + 1, 0));  // two repeats in all: the winding's parity kept
    for (int column = 0; column <= n; ++column) strip.push_back(at(row + 1, column)), strip.push_back(at(row, column));
    if (joined && row + 1 < n) strip.push_back(at(row, n));
  }
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << (n + 1) * (n + 1)
      << "\nproperty float x\nproperty float y\nproperty float z\nelement tristrips 1\n"
         "property list int int vertex_indices\nend_header\n";
  for (int row = 0; row <= n; ++row)
    for (int column = 0; column <= n; ++column) out << column << ' ' << row << " 0\n";
  out << strip.size();
  for (int v : strip) out << ' ' << v;
  out << '\n';
}

TEST_F(Cells, TristripsPackToEveryQuadOfTheGridFacingUp) {
  constexpr int n = 48;
  for (bool joined : {false, true}) {
    const fs::path ply = dir_ / (joined ? "joined.ply" : "rows.ply");
    write_tristrip_grid(ply, n, joined);
    OutOfCoreOptions o = options();
    o.cell_triangles = 2 * n * n / 3 + 1;
    o.build.lod_count = 2;
    o.build.cluster_triangles = 128;
    o.write.quantize = false;  // the grid's integer positions, exactly
    const fs::path out = dir_ / (joined ? "joined.ipb" : "rows.ipb");
    auto packed = pack_out_of_core(ply, out, o);
    ASSERT_TRUE(packed) << packed.error().message;
    EXPECT_EQ(packed->plan.input_triangles, std::size_t(2 * n * n)) << "joined " << joined;
    auto package = streaming::Package::open(out);
    ASSERT_TRUE(package) << package.error().message;
    auto pm = read_mesh(*package);
    ASSERT_TRUE(pm) << pm.error().message;
    std::set<std::pair<int, int>> quads;  // each quad's lower-left corner, twice (two triangles)
    std::size_t down = 0, triangles = 0;
    for (const auto& cluster : pm->clusters) {
      const auto& lod = cluster.lods.front();
      for (std::size_t i = 0; i < lod.indices.size(); i += 3) {
        const vec3 a = lod.fine[lod.indices[i]].position, b = lod.fine[lod.indices[i + 1]].position,
                   c = lod.fine[lod.indices[i + 2]].position;
        down += glm::cross(b - a, c - a).z <= 0.0f;
        quads.insert({int(std::min({a.x, b.x, c.x})), int(std::min({a.y, b.y, c.y}))});
        ++triangles;
      }
    }
    EXPECT_EQ(triangles, std::size_t(2 * n * n));
    EXPECT_EQ(down, 0u) << "a strip triangle wound the wrong way (joined " << joined << ")";
    EXPECT_EQ(quads.size(), std::size_t(n * n)) << "a quad missing (joined " << joined << ")";
  }
}

}  // namespace
