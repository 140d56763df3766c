// run_slurm_pack (tools/ictinus-pack/slurm.hpp) on the one-node test cluster
// (one_node_slurm.sh, the CTest fixture slurm_cluster), with stand_in_pack.sh in
// place of ictinus-pack: its cells and merge only write small files.
#include "slurm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ictinus::LogLevel;
using ictinus::Reporter;
using ictinus::pack_tool::run_slurm_pack;
using ictinus::pack_tool::SlurmPack;

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

struct Captured {
  std::vector<std::string> info;
  float last_progress = -1.0f;
  Reporter reporter() {
    Reporter r;
    r.log = [this](LogLevel level, std::string_view text) {
      if (level == LogLevel::kInfo) info.emplace_back(text);
    };
    r.progress = [this](std::string_view, float fraction) { last_progress = fraction; };
    return r;
  }
};

class SlurmPackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // ctest sets SLURM_CONF (the fixture's cluster); by hand, the same default.
    setenv("SLURM_CONF", SLURM_TEST_CONF, 0);
    // A space, a quote and a '%' (sbatch's file name patterns) in WORK: paths must
    // reach the jobs untouched.
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    root_ = fs::path(SLURM_TEST_DIR) / test;
    fs::remove_all(root_);
    work_ = root_ / "work dir 'q' %a";
    fs::create_directories(work_);
  }

  SlurmPack job(std::uint32_t cells) {
    write(work_ / "cells", std::to_string(cells));
    SlurmPack pack;
    pack.executable = STAND_IN_PACK;
    pack.work = work_;
    pack.output = root_ / "out.ipb";
    pack.cells = cells;
    pack.poll_seconds = 0.5;
    return pack;
  }

  fs::path root_, work_;
};

TEST_F(SlurmPackTest, RunsEveryCellThenTheMerge) {
  SlurmPack pack = job(5);
  pack.merge_arguments = {"--report", (root_ / "r.json").string()};
  Captured captured;
  const auto result = run_slurm_pack(pack, captured.reporter());
  ASSERT_TRUE(result.ok()) << result.error().message;
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(fs::exists(work_ / ("cell-" + std::to_string(i) + ".done"))) << i;
    EXPECT_NE(read(work_ / "logs" / ("cell-" + std::to_string(i) + ".log")).find("stand-in: cell " + std::to_string(i)),
              std::string::npos)
        << i;
  }
  // The stand-in's merge fails unless every cell is done before it.
  EXPECT_EQ(read(pack.output), "merged 5 cells; arguments: --report " + (root_ / "r.json").string() + "\n");
  EXPECT_EQ(captured.last_progress, 1.0f);
  ASSERT_FALSE(captured.info.empty());
  EXPECT_NE(captured.info.front().find("slurm: cells submitted as job "), std::string::npos) << captured.info.front();
  bool counted = false;
  for (const std::string& line : captured.info)
    counted |= line.find(": cells 5 done, 0 running, 0 pending") != std::string::npos;
  EXPECT_TRUE(counted);
  EXPECT_NE(captured.info.back().find("merge done: " + pack.output.string()), std::string::npos)
      << captured.info.back();
}

TEST_F(SlurmPackTest, AFailedCellFailsTheRunNamingItsLog) {
  SlurmPack pack = job(3);
  write(work_ / "fail-cell", "1");
  Captured captured;
  const auto result = run_slurm_pack(pack, captured.reporter());
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  EXPECT_EQ(message.rfind("--slurm: cell 1 (job ", 0), 0u) << message;
  EXPECT_NE(message.find(") FAILED; its log: " + (work_ / "logs" / "cell-1.log").string()), std::string::npos)
      << message;
  EXPECT_NE(message.find("rerun with `stand_in_pack.sh cell " + work_.string() + " 1`"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_FALSE(fs::exists(pack.output));
  EXPECT_NE(read(work_ / "logs" / "cell-1.log").find("fails on purpose"), std::string::npos);
}

// Settling (pipeline::settle_cells in ictinus-pack) lists cells to build again: each
// round's as one array job, before the merge. The stand-in's merge fails unless
// every cell is done, so the settle below undoes the cells it lists.
TEST_F(SlurmPackTest, SettlingBuildsTheListedCellsAgainAsArrayJobsBeforeTheMerge) {
  SlurmPack pack = job(6);
  const std::vector<std::vector<std::uint32_t>> rounds = {{1, 3, 4, 5}, {3}, {}};
  std::size_t settled = 0;
  pack.settle = [&]() -> ictinus::Result<std::vector<std::uint32_t>> {
    EXPECT_LT(settled, rounds.size());
    const std::vector<std::uint32_t>& cells = rounds[std::min(settled++, rounds.size() - 1)];
    for (std::uint32_t c : cells) fs::remove(work_ / ("cell-" + std::to_string(c) + ".done"));
    return cells;
  };
  Captured captured;
  const auto result = run_slurm_pack(pack, captured.reporter());
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_EQ(settled, 3u);
  EXPECT_EQ(read(pack.output), "merged 6 cells; arguments: \n");
  EXPECT_NE(read(work_ / "logs" / "cell-4.settle-1.log").find("stand-in: cell 4"), std::string::npos);
  EXPECT_NE(read(work_ / "logs" / "cell-3.settle-2.log").find("stand-in: cell 3"), std::string::npos);
  EXPECT_FALSE(fs::exists(work_ / "logs" / "cell-0.settle-1.log"));
  EXPECT_NE(read(work_ / "logs" / "cell-3.log").find("stand-in: cell 3"), std::string::npos) << "the first build's log";
  std::vector<std::string> round_lines;
  for (const std::string& line : captured.info)
    if (line.find("slurm: settling round ") != std::string::npos) round_lines.push_back(line);
  ASSERT_EQ(round_lines.size(), 2u);
  EXPECT_EQ(round_lines[0].rfind("slurm: settling round 1: 4 cells built again as job ", 0), 0u) << round_lines[0];
  EXPECT_EQ(round_lines[1].rfind("slurm: settling round 2: 1 cells built again as job ", 0), 0u) << round_lines[1];
  bool counted = false;
  for (const std::string& line : captured.info)
    counted |= line.find(": cells 4 done, 0 running, 0 pending") != std::string::npos;
  EXPECT_TRUE(counted) << "round 1's job followed like the first";
}

TEST_F(SlurmPackTest, ACellFailingWhileSettlingFailsTheRunNamingItsLog) {
  SlurmPack pack = job(3);
  pack.settle = [&]() -> ictinus::Result<std::vector<std::uint32_t>> {
    write(work_ / "fail-cell", "2");
    return std::vector<std::uint32_t>{0, 2};
  };
  const auto result = run_slurm_pack(pack, Reporter());
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  EXPECT_EQ(message.rfind("--slurm: cell 2 (job ", 0), 0u) << message;
  EXPECT_NE(message.find(", settling round 1) FAILED; its log: " + (work_ / "logs" / "cell-2.settle-1.log").string()),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("rerun with `stand_in_pack.sh cell " + work_.string() + " 2`"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_FALSE(fs::exists(pack.output)) << "no merge after a failed round";
}

TEST_F(SlurmPackTest, ASettlingErrorIsTheRunsError) {
  SlurmPack pack = job(2);
  pack.settle = []() -> ictinus::Result<std::vector<std::uint32_t>> {
    return ictinus::make_error("WORK", "cell 1 is not built");
  };
  const auto result = run_slurm_pack(pack, Reporter());
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message, "WORK: cell 1 is not built");
  EXPECT_FALSE(fs::exists(pack.output));
}

TEST_F(SlurmPackTest, AFailedMergeFailsTheRunNamingItsLog) {
  SlurmPack pack = job(2);
  write(work_ / "fail-merge", "");
  const auto result = run_slurm_pack(pack, Reporter());
  ASSERT_FALSE(result.ok());
  const std::string& message = result.error().message;
  EXPECT_EQ(message.rfind("--slurm: the merge (job ", 0), 0u) << message;
  EXPECT_NE(message.find(") FAILED; its log: " + (work_ / "logs" / "merge.log").string()), std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(pack.output));
  EXPECT_NE(read(work_ / "logs" / "merge.log").find("fails on purpose"), std::string::npos);
}

TEST_F(SlurmPackTest, SbatchNotOnPath) {
  const std::string path = std::getenv("PATH");
  fs::create_directories(root_ / "empty");
  setenv("PATH", (root_ / "empty").c_str(), 1);
  const auto result = run_slurm_pack(job(2), Reporter());
  setenv("PATH", path.c_str(), 1);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message, "--slurm: sbatch not found: is Slurm installed and on PATH?");
}

TEST_F(SlurmPackTest, SbatchRefusingIsQuoted) {
  SlurmPack pack = job(2);
  pack.sbatch_options = {"--partition=no-such-partition"};
  const auto result = run_slurm_pack(pack, Reporter());
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message.rfind("--slurm: sbatch refused the cells: \"sbatch: error: ", 0), 0u)
      << result.error().message;
  EXPECT_NE(result.error().message.find("nvalid partition"), std::string::npos) << result.error().message;
}

}  // namespace
