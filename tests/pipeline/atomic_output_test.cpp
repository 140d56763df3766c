// Outputs appear whole or not at all (core/output_file.hpp): ictinus-pack killed
// while it writes leaves the package that was there before intact and no file
// under the output's name, and the next pack removes the temporary the killed
// one left. A --report that cannot be written fails the run without a partial
// report.
#include "run_tool.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

using ictinus::test_tools::run;
using ictinus::test_tools::slurp;

namespace {

// The files in `dir` whose name holds ".tmp-".
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(entry.path());
  return found;
}

class AtomicOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ictinus_atomic_output_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicOutput, APackKilledMidWriteLeavesThePreviousPackageAndTheNextPackCleansUp) {
  // A mesh whose package takes a few tenths of a second to write.
  const fs::path mesh = dir_ / "scene" / "parthenon.ply";
  ASSERT_EQ(
      run(std::string(SCENE_EXE) + " parthenon --triangles 400000 -o " + (dir_ / "scene").string(), dir_ / "scene.log"),
      0)
      << slurp(dir_ / "scene.log");
  const fs::path package = dir_ / "temple.ipb";
  ASSERT_EQ(run(std::string(PACK_EXE) + " " + mesh.string() + " -o " + package.string(), dir_ / "first.log"), 0)
      << slurp(dir_ / "first.log");
  const std::string previous = slurp(package);
  ASSERT_FALSE(previous.empty());

  // Pack again (other clusters, so other bytes), killed once the package is being written.
  const std::string output = package.string(), input = mesh.string();
  std::vector<char*> argv{const_cast<char*>(PACK_EXE),
                          const_cast<char*>(input.c_str()),
                          const_cast<char*>("-o"),
                          const_cast<char*>(output.c_str()),
                          const_cast<char*>("--cluster-triangles"),
                          const_cast<char*>("1024"),
                          nullptr};
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, PACK_EXE, nullptr, nullptr, argv.data(), environ), 0);
  const fs::path temporary = dir_ / ("temple.tmp-" + std::to_string(child) + ".ipb");
  bool killed_mid_write = false;
  for (const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
       std::chrono::steady_clock::now() < give_up;) {
    std::error_code ec;
    if (fs::file_size(temporary, ec) > 0 && !ec) {
      killed_mid_write = ::kill(child, SIGKILL) == 0;
      break;
    }
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child) {
      child = 0;  // finished before it was seen writing
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (child != 0) ::waitpid(child, nullptr, 0);
  ASSERT_TRUE(killed_mid_write) << "the pack ended before its package was seen being written";

  EXPECT_EQ(slurp(package), previous) << "the package that was there is intact";
  ASSERT_EQ(temporaries(dir_), std::vector<fs::path>{temporary}) << "the killed pack's temporary is all it left";

  // The next pack to that output removes the dead process's temporary.
  const fs::path bunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
  if (!fs::exists(bunny)) GTEST_SKIP() << bunny << " missing: run scripts/setup.sh";
  ASSERT_EQ(run(std::string(PACK_EXE) + " " + bunny.string() + " -o " + output, dir_ / "third.log"), 0)
      << slurp(dir_ / "third.log");
  EXPECT_TRUE(temporaries(dir_).empty());
  EXPECT_NE(slurp(package), previous);
}

TEST_F(AtomicOutput, AReportThatCannotBeWrittenFailsTheRunAndLeavesNoPartialFile) {
  const fs::path bunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
  if (!fs::exists(bunny)) GTEST_SKIP() << bunny << " missing: run scripts/setup.sh";
  const fs::path report = dir_ / "no_such_folder" / "report.json";
  EXPECT_EQ(run(std::string(PACK_EXE) + " " + bunny.string() + " -o " + (dir_ / "b.ipb").string() + " --report " +
                    report.string(),
                dir_ / "log"),
            1);
  const std::string log = slurp(dir_ / "log");
  EXPECT_NE(log.find(report.string()), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "b.ipb")) << "refused before packing";
  EXPECT_TRUE(temporaries(dir_).empty());
}

}  // namespace
