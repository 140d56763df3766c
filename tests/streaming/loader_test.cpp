// streaming loader thread: loads what the package holds, in priority order,
// retries and reports read errors, and honours a throttled disk.
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/loader.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <set>
#include <thread>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::streaming;

namespace {

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(4),
                                                  {.lod_count = 3, .cluster_triangles = 512});
    ASSERT_TRUE(pm) << pm.error().message;
    mesh_ = std::move(*pm);
    auto coarse = cbh::build_coarse_buffer(mesh_);
    ASSERT_TRUE(coarse);
    path_ = fs::temp_directory_path() /
            ("ictinus_loader_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".ipb");
    ASSERT_TRUE(pipeline::write_package(path_, mesh_, *coarse));
    auto package = Package::open(path_);
    ASSERT_TRUE(package) << package.error().message;
    package_.emplace(std::move(*package));
  }
  void TearDown() override { fs::remove(path_); }

  std::vector<LoadResult> drain(Loader& loader) {
    loader.wait_idle();
    std::vector<LoadResult> out;
    loader.poll(out);
    return out;
  }

  pb_geometry::ProgressiveMesh mesh_;
  fs::path path_;
  std::optional<Package> package_;
};

TEST_F(LoaderTest, LoadsEveryBufferAsStored) {
  Loader loader(*package_);
  const int lods = mesh_.lod_count;
  for (std::uint32_t c = 0; c < mesh_.clusters.size(); ++c)
    for (int lod = 0; lod < lods; ++lod)
      loader.submit({.buffer = c * std::uint32_t(lods) + std::uint32_t(lod), .cluster = c, .lod = lod});
  const auto results = drain(loader);
  ASSERT_EQ(results.size(), mesh_.clusters.size() * std::size_t(lods));
  std::set<std::uint32_t> seen;
  for (const LoadResult& r : results) {
    ASSERT_TRUE(r.chunks) << r.chunks.error().message;
    seen.insert(r.buffer);
    const std::uint32_t cluster = r.buffer / std::uint32_t(lods);
    const int lod = int(r.buffer % std::uint32_t(lods));
    auto want = package_->read_lod(cluster, lod);  // what the package holds, read on this thread
    ASSERT_TRUE(want);
    const pipeline::LodBuffers loaded = pipeline::to_buffers(*r.chunks);
    ASSERT_EQ(loaded.fine.size(), mesh_.clusters[cluster].lods[std::size_t(lod)].fine.size());
    EXPECT_EQ(r.chunks->vertex_count(), loaded.fine.size());
    EXPECT_EQ(r.chunks->fine, want->fine);
    EXPECT_EQ(r.chunks->indices, want->indices);
    EXPECT_EQ(r.attempts, 1);
  }
  EXPECT_EQ(seen.size(), results.size());
  EXPECT_EQ(loader.failed_attempts(), 0u);
}

TEST_F(LoaderTest, MostImportantFirst) {
  // A slow disk keeps the loader busy with the first request while the rest queue up.
  Loader loader(*package_, {.latency_ms = 20.0});
  for (int i = 0; i < 8; ++i) loader.submit({.buffer = std::uint32_t(i), .cluster = 0, .lod = 0, .priority = i % 4});
  const auto results = drain(loader);
  ASSERT_EQ(results.size(), 8u);
  // After the first (already started), priorities never increase.
  for (std::size_t i = 2; i < results.size(); ++i)
    EXPECT_GE(int(results[i - 1].buffer % 4), int(results[i].buffer % 4)) << "result " << i;
}

TEST_F(LoaderTest, RetriesThenReportsReadErrors) {
  LoaderOptions options;
  options.retries = 2;
  options.inject_failure = [](std::uint32_t buffer, int attempt) {
    return (buffer == 1 && attempt == 0) || buffer == 2;  // 1 fails once, 2 always
  };
  Loader loader(*package_, options);
  for (std::uint32_t b = 0; b < 4; ++b) loader.submit({.buffer = b, .cluster = b, .lod = 0});
  for (const LoadResult& r : drain(loader)) {
    if (r.buffer == 2) {
      ASSERT_FALSE(r.chunks);
      EXPECT_EQ(r.attempts, 3);
      EXPECT_NE(r.chunks.error().message.find("cluster 2 LOD 0: read error"), std::string::npos);
    } else {
      EXPECT_TRUE(r.chunks) << r.buffer;
      EXPECT_EQ(r.attempts, r.buffer == 1 ? 2 : 1);
    }
  }
  EXPECT_EQ(loader.failed_attempts(), 4u);
}

TEST_F(LoaderTest, ThrottledDiskTakesAtLeastItsTime) {
  std::uint64_t stored = 0;
  for (ChunkKind kind :
       {ChunkKind::kIndices, ChunkKind::kFineVertices, ChunkKind::kCoarseVertices, ChunkKind::kParents})
    stored += package_->find(0, 0, kind)->stored_bytes;
  const double rate = double(stored) * 10.0;  // 0.1 s per load
  Loader loader(*package_, {.throttle_bytes_per_second = rate});
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) loader.submit({.buffer = std::uint32_t(i), .cluster = 0, .lod = 0});
  drain(loader);
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.3);
  EXPECT_EQ(loader.bytes_read(), 3 * stored);
}

TEST_F(LoaderTest, StopsWithWorkPending) {
  auto loader = std::make_unique<Loader>(*package_, LoaderOptions{.latency_ms = 50.0});
  for (int i = 0; i < 20; ++i) loader->submit({.buffer = std::uint32_t(i), .cluster = 0, .lod = 0});
  loader.reset();  // must not hang or crash
  SUCCEED();
}

TEST_F(LoaderTest, StopsAtOnceDuringASimulatedDelay) {
  // A disk that takes an hour a request: the loader is stopped in the middle of the
  // first one's delay. Destruction must not sit out the hour (it waits on the same
  // condition as new work); a hang here times the test out.
  auto loader = std::make_unique<Loader>(*package_, LoaderOptions{.latency_ms = 3.6e6});
  loader->submit({.buffer = 0, .cluster = 0, .lod = 0});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the read is done, the delay begun
  const auto start = std::chrono::steady_clock::now();
  loader.reset();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

}  // namespace
