// ictinus-pack's out-of-core commands: plan, cell and merge by hand give the
// package the one-command form gives; a plan replaces the plan in its folder; a
// cell past the last exits 1 naming the
// count; the reports have the in-core report's per-cluster keys and the memory peak.
#include <nlohmann/json.hpp>

#include "run_tool.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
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

class PackSteps : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / "ictinus_pack_steps";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_EQ(run(std::string(SCENE_EXE) + " parthenon -q --triangles 120000 -o " + (dir_ / "scene").string(),
                  dir_ / "scene.log"),
              0)
        << slurp(dir_ / "scene.log");
    mesh_ = (dir_ / "scene/parthenon.ply").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string pack(const std::string& arguments) const { return std::string(PACK_EXE) + " " + arguments; }

  fs::path dir_;
  std::string mesh_;
};

TEST_F(PackSteps, ByHandTheyGiveTheOneCommandPackageAndItsReport) {
  const std::string work = (dir_ / "work").string(), cells = "--cell-triangles 40000";
  ASSERT_EQ(run(pack(mesh_ + " -o " + (dir_ / "one.ipb").string() + " --max-memory 500 --jobs 2 " + cells +
                     " --report " + (dir_ / "one.json").string()),
                dir_ / "one.log"),
            0)
      << slurp(dir_ / "one.log");
  ASSERT_EQ(run(pack("plan " + mesh_ + " -o " + work + " --max-memory 500 " + cells), dir_ / "plan.log"), 0)
      << slurp(dir_ / "plan.log");
  const nlohmann::json plan = nlohmann::json::parse(slurp(dir_ / "work/plan.json"));
  const std::size_t count = plan.at("cells").size();
  ASSERT_GE(count, 3u);

  // Planning again into the same folder replaces the plan, to the same cells; a file is no work folder.
  ASSERT_EQ(run(pack("plan " + mesh_ + " -o " + work + " --max-memory 500 " + cells), dir_ / "plan.log"), 0)
      << slurp(dir_ / "plan.log");
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "work/plan.json")).at("cells"), plan.at("cells"));
  EXPECT_EQ(run(pack("plan " + mesh_ + " -o " + mesh_), dir_ / "file.log"), 1);
  EXPECT_NE(slurp(dir_ / "file.log").find("is a file"), std::string::npos) << slurp(dir_ / "file.log");

  // A cell past the last: exit 1, one line that says how many there are.
  EXPECT_EQ(run(pack("cell " + work + " " + std::to_string(count)), dir_ / "past.log"), 1);
  const std::string past = slurp(dir_ / "past.log");
  EXPECT_NE(past.find("the plan has " + std::to_string(count) + " cells, 0 to " + std::to_string(count - 1)),
            std::string::npos)
      << past;
  EXPECT_EQ(past.find('\n'), past.size() - 1) << past;

  // The merge before every cell is built: refused, naming the first missing cell, nothing written.
  EXPECT_EQ(run(pack("merge " + work + " -o " + (dir_ / "early.ipb").string()), dir_ / "early.log"), 1);
  EXPECT_NE(slurp(dir_ / "early.log").find("cell 0 is not built"), std::string::npos) << slurp(dir_ / "early.log");
  EXPECT_FALSE(fs::exists(dir_ / "early.ipb"));

  for (std::size_t c = 0; c < count; ++c)
    ASSERT_EQ(run(pack("cell " + work + " " + std::to_string(c)), dir_ / "cell.log"), 0) << slurp(dir_ / "cell.log");
  ASSERT_EQ(run(pack("merge " + work + " -o " + (dir_ / "merged.ipb").string() + " --report " +
                     (dir_ / "merged.json").string()),
                dir_ / "merge.log"),
            0)
      << slurp(dir_ / "merge.log");
  EXPECT_EQ(slurp(dir_ / "merged.ipb"), slurp(dir_ / "one.ipb")) << "by hand packed differently";

  for (const char* name : {"one.json", "merged.json"}) {
    SCOPED_TRACE(name);
    const nlohmann::json report = nlohmann::json::parse(slurp(dir_ / name));
    EXPECT_EQ(report.at("mode"), "out-of-core");
    EXPECT_GT(report.at("peak_memory_bytes").get<double>(), 0.0);
    const auto& clusters = report.at("clusters");
    ASSERT_FALSE(clusters.empty());
    // Per cluster and LOD, as the in-core report: the triangles add up to the totals.
    const std::vector<std::size_t> totals = report.at("lod_triangles");
    std::vector<std::size_t> sums(totals.size(), 0);
    for (const auto& cluster : clusters)
      for (std::size_t l = 0; l < totals.size(); ++l)
        sums[l] += cluster.at("lods").at(l).at("triangles").get<std::size_t>();
    EXPECT_EQ(sums, totals);
    EXPECT_EQ(totals.front(), report.at("input").at("triangles").get<std::size_t>());
    EXPECT_EQ(report.at("cells").size(), count);
  }
}

}  // namespace
