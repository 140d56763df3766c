// streaming: the loader thread.
#include <ictinus/streaming/loader.hpp>

#include <algorithm>
#include <chrono>

namespace ictinus::streaming {

namespace {
// The longest simulated delay of one request (LoaderOptions::latency_ms and throttle): a day.
constexpr double kMaxDelaySeconds = 86400.0;
}  // namespace

Loader::Loader(const Package& package, LoaderOptions options)
    : package_(package), options_(std::move(options)), thread_([this] { run(); }) {}

Loader::~Loader() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void Loader::submit(const LoadRequest& request) {
  {
    std::lock_guard lock(mutex_);
    pending_.push_back({request, sequence_++});
  }
  wake_.notify_one();
}

void Loader::poll(std::vector<LoadResult>& out) {
  std::lock_guard lock(mutex_);
  for (LoadResult& r : done_) out.push_back(std::move(r));
  done_.clear();
}

void Loader::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return pending_.empty() && busy_ == 0; });
}

void Loader::run() {
  for (;;) {
    LoadRequest request;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !pending_.empty(); });
      if (stop_) return;
      // The most important pending request: highest priority, then the oldest.
      auto best = std::min_element(pending_.begin(), pending_.end(), [](const Pending& a, const Pending& b) {
        if (a.request.priority != b.request.priority) return a.request.priority > b.request.priority;
        return a.sequence < b.sequence;
      });
      request = best->request;
      pending_.erase(best);
      ++busy_;
    }

    LoadResult result;
    result.buffer = request.buffer;
    const bool textures = options_.textures && package_.info().has_textures;
    for (int attempt = 0; attempt <= options_.retries; ++attempt) {
      result.attempts = attempt + 1;
      const auto start = std::chrono::steady_clock::now();
      std::uint64_t stored = 0;
      for (ChunkKind kind : {ChunkKind::kIndices, ChunkKind::kFineVertices, ChunkKind::kCoarseVertices,
                             ChunkKind::kParents, ChunkKind::kAmbient, ChunkKind::kAmbientCoarse})
        if (const ChunkEntry* e = package_.find(request.cluster, request.lod, kind)) stored += e->stored_bytes;
      if (textures)
        for (int lod = request.lod; lod <= std::min(request.lod + 1, package_.info().lod_count - 1); ++lod)
          for (ChunkKind kind : {ChunkKind::kTexture, ChunkKind::kTextureOcclusion})
            if (const ChunkEntry* e = package_.find(request.cluster, lod, kind)) stored += e->stored_bytes;
      if (options_.inject_failure && options_.inject_failure(request.buffer, attempt)) {
        result.chunks =
            make_error(package_.path().string(), "cluster " + std::to_string(request.cluster) + " LOD " +
                                                     std::to_string(request.lod) + ": read error (injected)");
      } else {
        result.chunks = package_.read_lod(request.cluster, request.lod, textures);
      }
      // A slow disk: latency per request plus the stored bytes at the throttled rate.
      // Waited on the wake condition, so a stopping loader never sits out a long delay.
      double seconds = std::max(options_.latency_ms, 0.0) * 1e-3;
      if (options_.throttle_bytes_per_second > 0.0) seconds += double(stored) / options_.throttle_bytes_per_second;
      seconds = std::min(seconds, kMaxDelaySeconds);
      {
        std::unique_lock lock(mutex_);
        const auto until = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double>(seconds));
        if (wake_.wait_until(lock, until, [this] { return stop_; })) return;
      }
      if (result.chunks) {
        bytes_read_ += stored;
        break;
      }
      ++failed_attempts_;
    }

    {
      std::lock_guard lock(mutex_);
      done_.push_back(std::move(result));
      --busy_;
      if (pending_.empty() && busy_ == 0) idle_.notify_all();
    }
  }
}

}  // namespace ictinus::streaming
