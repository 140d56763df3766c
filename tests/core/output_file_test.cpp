// core/output_file.hpp: an output appears whole under its name or not at all, the
// file that was there survives a failed write, and the temporaries of dead
// processes are removed while a live process's are kept.
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/output_file.hpp>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The id of a process that has exited (and been reaped): no process runs under it.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ictinus_output_file_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OutputFileTest, TheTemporaryKeepsTheExtensionBesideThePath) {
  EXPECT_EQ(temporary_path(dir_ / "day.mp4", "42"), dir_ / "day.tmp-42.mp4");
  EXPECT_EQ(temporary_path(dir_ / "sky.isky", "42"), dir_ / "sky.tmp-42.isky");
  EXPECT_EQ(temporary_path(dir_ / "work", "42-3"), dir_ / "work.tmp-42-3");
}

TEST_F(OutputFileTest, NothingAppearsUntilCommitAndAnUncommittedOutputLeavesThePreviousFile) {
  const fs::path path = dir_ / "report.json";
  std::ofstream(path) << "previous";
  {
    OutputFile out(path);
    std::ofstream(out.temporary()) << "half writ";
    EXPECT_EQ(slurp(path), "previous");
  }  // an error path: never committed
  EXPECT_EQ(slurp(path), "previous");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), {}), 1) << "the temporary is gone";
  {
    OutputFile out(path);
    std::ofstream(out.temporary()) << "complete";
    ASSERT_TRUE(out.commit().ok());
  }
  EXPECT_EQ(slurp(path), "complete");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), {}), 1);
}

TEST_F(OutputFileTest, ErrorsNameTheOutputNotItsTemporary) {
  const fs::path path = dir_ / "no_such_folder" / "out.json";
  auto written = write_file(path, "x");
  ASSERT_FALSE(written);
  EXPECT_NE(written.error().message.find(path.string()), std::string::npos) << written.error().message;
  EXPECT_EQ(written.error().message.find(".tmp-"), std::string::npos) << written.error().message;
}

TEST_F(OutputFileTest, StaleTemporariesOfDeadProcessesAreRemovedAndALiveOnesKept) {
  const fs::path path = dir_ / "scan.ipb";
  const fs::path dead = temporary_path(path, std::to_string(dead_pid()));
  const fs::path dead_folder = temporary_path(dir_ / "work", std::to_string(dead_pid()) + "-2");
  const fs::path live = temporary_path(path, std::to_string(::getppid()));  // the test runner's parent runs
  const fs::path other = dir_ / "scan.tmp-notapid.ipb", unrelated = dir_ / "scanner.tmp-1.ipb";
  for (const fs::path& p : {dead, live, other, unrelated}) std::ofstream(p) << "x";
  fs::create_directories(dead_folder / "inside");
  EXPECT_EQ(remove_stale_temporaries(path), 1u);
  EXPECT_EQ(remove_stale_temporaries(dir_ / "work"), 1u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead_folder));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(unrelated));
  // An OutputFile for the path does the same.
  std::ofstream(dead) << "x";
  { OutputFile out(path); }
  EXPECT_FALSE(fs::exists(dead));
}

TEST_F(OutputFileTest, AScratchDirectoryIsGoneOnEveryWayOut) {
  fs::path made;
  {
    auto scratch = ScratchDirectory::create(dir_, "ictinus-pack-work");
    ASSERT_TRUE(scratch.ok()) << scratch.error().message;
    made = scratch->path();
    std::ofstream(made / "spill.bin") << "x";
    EXPECT_TRUE(fs::is_directory(made));
  }
  EXPECT_FALSE(fs::exists(made));
}

TEST_F(OutputFileTest, AnImageIsWrittenOnlyUnderItsFormatsExtension) {
  const ImageF hdr(4, 2, 3, 0.5f);
  auto wrong = save_exr(dir_ / "sky.png", hdr);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("sky.png"), std::string::npos) << wrong.error().message;
  EXPECT_FALSE(fs::exists(dir_ / "sky.png"));
  EXPECT_FALSE(save_png(dir_ / "shot.exr", Image8(4, 2, 3)).ok());
  ASSERT_TRUE(save_exr(dir_ / "sky.exr", hdr).ok());
  ASSERT_TRUE(save_png(dir_ / "shot.png", Image8(4, 2, 3)).ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), {}), 2) << "no temporaries left";
}

}  // namespace
