// Runs a sample executable headless in a scratch folder and reads back what it
// wrote: shared by the tests of every sample.
#pragma once

#include <ictinus/core/image.hpp>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ictinus::sample_test {

struct SampleRun {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch folder per test, removed afterwards.
class SampleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("ictinus_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs `executable --headless args`, capturing stdout and stderr.
  SampleRun run(const std::string& executable, const std::string& args) const {
    return run_tool(executable, "--headless " + args);
  }
  // Runs `executable args` as it is (a command-line tool, not a sample).
  SampleRun run_tool(const std::string& executable, const std::string& args) const {
    const std::string command =
        executable + " " + args + " >" + (dir_ / "out.txt").string() + " 2>" + (dir_ / "err.txt").string();
    const int status = std::system(command.c_str());
    SampleRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "out.txt");
    r.err = slurp(dir_ / "err.txt");
    return r;
  }

  // Writes a camera path file and returns its path.
  std::filesystem::path write_path(const std::string& json, const std::string& name = "path.json") const {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << json;
    return p;
  }

  std::filesystem::path dir_;
};

// Pure magenta (255, 0, 255): what the backfaces views paint a visible back face with.
inline std::size_t count_magenta(const Image8& image) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      n += image.at(x, y, 0) == 255 && image.at(x, y, 1) == 0 && image.at(x, y, 2) == 255;
  return n;
}

// Bad input: exit 1 and exactly one line on stderr that names the input.
inline void expect_one_line_error(const SampleRun& run, const std::string& names) {
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(names), std::string::npos) << run.err;
}

}  // namespace ictinus::sample_test
