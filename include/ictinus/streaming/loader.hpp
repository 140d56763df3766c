// ictinus/streaming/loader.hpp: the loader thread (tier streaming_bake).
//
// The talk, "Memory management": "a separate thread loads data". The render
// thread submits requests (a buffer id and its cluster and LOD) and polls for
// results; the loader reads, verifies and decodes the chunks (Package::read_lod,
// with the buffer's textures when LoaderOptions::textures) in priority order, so
// the render thread never touches the disk; it hands over bytes (LodChunks). A failed read is
// retried, then reported; it never takes the loader down.
#pragma once

#include <ictinus/core/result.hpp>
#include <ictinus/streaming/package.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ictinus::streaming {

struct LoaderOptions {
  double throttle_bytes_per_second = 0.0;  // > 0: a slow disk, this many stored bytes per second
  double latency_ms = 0.0;                 // per request, like a seek
  int retries = 2;                         // extra attempts after a failed read
  // Load each buffer's textures with its geometry (Package::read_lod with textures:
  // its LOD's and the next coarser LOD's), where the package has them.
  bool textures = false;
  // Fault injection for tests: returns true to make attempt `attempt` (0-based) of
  // `buffer` fail as if the disk had returned an error.
  std::function<bool(std::uint32_t buffer, int attempt)> inject_failure;
};

struct LoadRequest {
  std::uint32_t buffer = 0;  // the caller's id (Residency's buffer index)
  std::uint32_t cluster = 0;
  int lod = 0;
  int priority = 0;  // higher first; equal priorities in submission order
};

struct LoadResult {
  std::uint32_t buffer = 0;
  Result<LodChunks> chunks = Error{"not loaded"};
  int attempts = 0;
};

class Loader {
 public:
  // Starts the thread. `package` must outlive the loader.
  Loader(const Package& package, LoaderOptions options = {});
  ~Loader();  // stops after the read in progress; pending requests are dropped
  Loader(const Loader&) = delete;
  Loader& operator=(const Loader&) = delete;

  void submit(const LoadRequest& request);
  // Moves finished results into `out` (appends); never blocks on the loader's work.
  void poll(std::vector<LoadResult>& out);
  // Blocks until every submitted request has a result (tests, tools).
  void wait_idle();

  std::uint64_t bytes_read() const { return bytes_read_.load(); }
  std::uint64_t failed_attempts() const { return failed_attempts_.load(); }

 private:
  void run();

  const Package& package_;
  LoaderOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  struct Pending {
    LoadRequest request;
    std::uint64_t sequence;  // submission order breaks priority ties
  };
  std::vector<Pending> pending_;  // short (the residency bounds loads in flight): scanned, not heaped
  std::vector<LoadResult> done_;
  std::uint64_t sequence_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  std::atomic<std::uint64_t> bytes_read_{0}, failed_attempts_{0};
  std::thread thread_;
};

}  // namespace ictinus::streaming
