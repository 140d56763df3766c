// Packages must not change when the code that writes them is reorganized: the
// XXH64 of ictinus-pack's output for bunny00 (plain, and textured with bent
// normals) and for the 120k-triangle generated Parthenon (textured, and out of
// core), as written by the release before the SDK was split into tiers (commit
// 872733e, same Debian 12 toolchain and libraries), re-baselined since: for
// package version 3 (the source frame), whose files for these +Y-up, metre inputs
// differ from version 2's only in the header's version field and checksum (with
// kPackageVersion set back to 2 they hash to the values before); and the out-of-core
// one for cells sized from the budget alone (no vertex table held while they build,
// so 64 MB gives cells of 89k triangles, where blocks were smaller) and again for
// seams that simplify (scheduled seam collapses), the format unchanged. All four again
// when the simplifier re-costed each collapse's neighbourhood at once (exact heap keys
// instead of stale lower bounds found out on pop), which takes a few different
// collapses; the format unchanged. The out-of-core one again for cuts without ears
// (the plan moves a triangle whose tip is its cell's only use of that vertex across
// the cut) and seams scheduled again where a cell refused a collapse, the format
// unchanged. The textured Parthenon again when the stretch optimizer stopped taking
// steps out of a chart's outline (a boundary vertex slid past its side's corner, or
// an interior vertex out of the outline's box; on this scene a few vertices by up to
// 2 % of the chart), the format unchanged. A change that means to change the format bumps
// kPackageVersion and these values together.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "run_tool.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;

using ictinus::test_tools::run;
using ictinus::test_tools::slurp;

namespace {

std::string xxh64_hex(const fs::path& p) {
  const std::string bytes = slurp(p);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH64(bytes.data(), bytes.size(), 0)));
  return hex;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

void expect_pack(const fs::path& dir, const std::string& input, const std::string& name, const std::string& options,
                 const std::string& expected) {
  const fs::path out = dir / (name + ".ipb"), log = dir / (name + ".log");
  ASSERT_EQ(run(std::string(PACK_EXE) + " " + input + " -o " + out.string() + " " + options, log), 0) << slurp(log);
  EXPECT_EQ(xxh64_hex(out), expected) << name << ": " << options;
}

}  // namespace

TEST(GoldenPackage, Bunny00IsByteIdentical) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const fs::path dir = fresh_dir("ictinus_golden_bunny");
  expect_pack(dir, kBunny.string(), "bunny", "", "0eac09ab14455a51");
  expect_pack(dir, kBunny.string(), "bunny_textured", "--textures --bent-normals 16", "b780b2abf027993e");
}

TEST(GoldenPackage, GeneratedParthenonIsByteIdentical) {
  const fs::path dir = fresh_dir("ictinus_golden_parthenon");
  ASSERT_EQ(run(std::string(SCENE_EXE) + " parthenon -q --triangles 120000 -o " + (dir / "scene").string(),
                dir / "scene.log"),
            0)
      << slurp(dir / "scene.log");
  const std::string ply = (dir / "scene/parthenon.ply").string();
  expect_pack(dir, ply, "parthenon", "--textures --cluster-triangles 1024", "0d63472fd387393b");
  expect_pack(dir, ply, "parthenon_out_of_core", "--max-memory 64 --cluster-triangles 1024", "f719bac6fbc3d3c3");
}
