// ictinus/streaming/residency.hpp: which progressive buffers live in system and
// video memory. Runtime header (GLM + core and its LOD bands); nothing
// allocates per frame once reset() sized it.
//
// The talk, "Memory management": every frame each cluster's continuous LOD
// (band index + position in the band) gives each of its static buffers a priority:
//   3 (active)        the buffer of the integer part: system and video memory
//   2 (almost active) within e_video (0.75) of the continuous LOD: system and video
//   1 (needed soon)   within e_system (1.0): system memory
// "Within" is measured to the range [l, l + 1] of continuous LODs buffer l serves,
// not to the integer l: read as a point, a finer buffer would come within
// e_system only at the moment it becomes active, so a camera moving closer would
// never find it prefetched.
//   0 (not needed)    the rest: kept only while nothing more important needs the room
// With instancing, each instance states what it wants and a buffer takes the
// highest priority any instance gives it.
// Separate budgets for system and video memory are enforced by evicting the
// lowest priority first, least recently wanted first among equals (LRU). Loads
// and uploads are admitted only when they fit, so the budgets hold every frame.
// A cluster draws its active buffer when it is in video memory, else the best
// resident coarser one, else the CBH: never a hole; each such fallback is one
// "unavailable" event.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace ictinus::streaming {

// Continuous LOD of a cluster: the band of its nearest point plus how far into
// that band it is, in [lod, lod + 1); the coarsest LOD is exactly lod_count - 1.
// floor() of it is always LodBands::cluster_lod().
inline float continuous_lod(const LodBands& bands, const Sphere& bounds, const vec3& eye) {
  const float d = nearest_point_distance(bounds, eye);
  const int lod = bands.band_of(d);
  if (lod >= bands.lod_count - 1) return float(bands.lod_count - 1);
  const float start = bands.band_start(lod), end = bands.band_start(lod + 1);
  const float f = std::clamp((d - start) / (end - start), 0.0f, 0.999f);
  return float(lod) + f;
}

struct ResidencyOptions {
  float e_system = 1.0f;  // priority 1 threshold (the talk's default)
  float e_video = 0.75f;  // priority 2 threshold
  std::uint64_t system_budget = 512ull << 20;
  std::uint64_t video_budget = 256ull << 20;
  std::uint64_t upload_budget = 16ull << 20;  // bytes uploaded per frame at most
  bool prefetch = true;                       // false: only active (priority 3) buffers are loaded
  // Loads handed to the loader and not yet done; their bytes are reserved in the
  // system budget. Enough that the loader thread works on between frames: at 8 its
  // throughput was 8 buffers a frame, and the demo at llvmpipe's 4 fps, windowed,
  // still drew 2000 clusters coarser than wanted after 30 s (docs/streaming.md).
  int max_loads_in_flight = 64;
  int retry_after_frames = 30;  // a failed load is asked for again after this many frames
};

struct ResidencyStats {
  std::uint64_t system_bytes = 0;  // resident + loading
  std::uint64_t video_bytes = 0;
  std::uint32_t resident_system[4] = {};  // buffers in system memory, per priority
  std::uint32_t resident_video[4] = {};   // buffers in video memory, per priority
  std::uint32_t unavailable = 0;          // clusters drawing coarser than they want this frame
  std::uint32_t loads_started = 0;
  std::uint32_t uploads = 0;
  std::uint32_t evicted_system = 0;
  std::uint32_t evicted_video = 0;
};

class Residency {
 public:
  // Sizes everything for `cluster_count` clusters of `lod_count` LODs;
  // `system_bytes[b]` and `video_bytes[b]` are buffer b's sizes, b = cluster * lod_count + lod.
  void reset(std::uint32_t cluster_count, int lod_count, std::span<const std::uint64_t> system_bytes,
             std::span<const std::uint64_t> video_bytes, const ResidencyOptions& options) {
    options_ = options;
    clusters_ = cluster_count;
    lods_ = lod_count;
    const std::size_t n = std::size_t{cluster_count} * std::size_t(lod_count);
    system_size_.assign(system_bytes.begin(), system_bytes.end());
    video_size_.assign(video_bytes.begin(), video_bytes.end());
    state_.assign(n, {});
    continuous_.assign(cluster_count, float(lod_count - 1));
    pending_lod_.assign(cluster_count, float(lod_count - 1));
    pending_.assign(n, 0);
    for (auto* v : {&loads_, &uploads_, &evict_system_, &evict_video_, &scratch_, &victims_}) {
      v->clear();
      v->reserve(n);
    }
    stats_ = {};
    in_flight_ = 0;
    system_used_ = video_used_ = 0;
  }

  const ResidencyOptions& options() const { return options_; }
  void set_options(const ResidencyOptions& options) { options_ = options; }

  // Cluster c is wanted at continuous LOD `lod` this frame. Call it once per
  // cluster and instance: a buffer's priority is the highest any instance gives it,
  // so instances share residency. O(lod_count).
  void want(std::uint32_t cluster, float lod) {
    const int active = static_cast<int>(lod);
    for (int l = 0; l < lods_; ++l) {
      // Distance from the continuous LOD to the range [l, l + 1] that buffer l serves.
      const float gap = std::max({0.0f, float(l) - lod, lod - float(l + 1)});
      const std::uint8_t p = l == active ? 3 : gap <= options_.e_video ? 2 : gap <= options_.e_system ? 1 : 0;
      std::uint8_t& pending = pending_[index(cluster, l)];
      pending = std::max(pending, p);
    }
    pending_lod_[cluster] = std::min(pending_lod_[cluster], lod);
  }

  // Takes this frame's wants as the priorities, then decides evictions, loads and
  // uploads. O(buffers) plus sorting the candidates.
  void plan(std::uint64_t frame) {
    frame_ = frame;
    loads_.clear();
    uploads_.clear();
    evict_system_.clear();
    evict_video_.clear();
    stats_.loads_started = stats_.uploads = stats_.evicted_system = stats_.evicted_video = 0;

    for (std::uint32_t b = 0; b < state_.size(); ++b) {
      BufferState& s = state_[b];
      s.priority = std::exchange(pending_[b], std::uint8_t{0});
      if (s.priority > 0) s.last_wanted = frame;
    }
    for (std::uint32_t c = 0; c < clusters_; ++c) continuous_[c] = std::exchange(pending_lod_[c], float(lods_ - 1));

    // Loads: wanted in system memory, not there, not loading, not recently failed.
    const int min_load = options_.prefetch ? 1 : 3;
    scratch_.clear();
    for (std::uint32_t b = 0; b < state_.size(); ++b) {
      const BufferState& s = state_[b];
      if (s.priority >= min_load && !s.in_system && !s.loading && frame >= s.retry_frame) scratch_.push_back(b);
    }
    sort_by_importance(scratch_);
    for (std::uint32_t b : scratch_) {
      if (in_flight_ >= options_.max_loads_in_flight) break;
      if (!make_room(system_used_, options_.system_budget, system_size_[b], b, /*video=*/false)) break;
      state_[b].loading = true;
      system_used_ += system_size_[b];
      ++in_flight_;
      loads_.push_back(b);
      ++stats_.loads_started;
    }

    // Uploads: wanted in video memory (priority 2 and 3; only 3 without prefetch), in system memory.
    const int min_upload = options_.prefetch ? 2 : 3;
    scratch_.clear();
    for (std::uint32_t b = 0; b < state_.size(); ++b) {
      const BufferState& s = state_[b];
      if (s.priority >= min_upload && s.in_system && !s.in_video) scratch_.push_back(b);
    }
    sort_by_importance(scratch_);
    std::uint64_t uploaded = 0;
    for (std::uint32_t b : scratch_) {
      if (uploaded + video_size_[b] > options_.upload_budget && uploaded > 0) break;
      if (!make_room(video_used_, options_.video_budget, video_size_[b], b, /*video=*/true)) break;
      state_[b].in_video = true;
      video_used_ += video_size_[b];
      uploaded += video_size_[b];
      uploads_.push_back(b);
      ++stats_.uploads;
    }
    refresh_stats();
  }

  // This frame's decisions. The caller starts the loads, performs the uploads and
  // frees the evicted buffers' memory (system copies and GPU buffers).
  std::span<const std::uint32_t> loads() const { return loads_; }
  std::span<const std::uint32_t> uploads() const { return uploads_; }
  std::span<const std::uint32_t> evicted_system() const { return evict_system_; }
  std::span<const std::uint32_t> evicted_video() const { return evict_video_; }

  // A load finished: the buffer is now in system memory (its room was reserved).
  void on_loaded(std::uint32_t b) {
    BufferState& s = state_[b];
    if (!s.loading) return;
    s.loading = false;
    s.in_system = true;
    --in_flight_;
  }
  // A load failed (after the loader's retries): the reservation is returned and the
  // buffer asked for again after options.retry_after_frames.
  void on_load_failed(std::uint32_t b) {
    BufferState& s = state_[b];
    if (!s.loading) return;
    s.loading = false;
    system_used_ -= system_size_[b];
    s.retry_frame = frame_ + static_cast<std::uint64_t>(options_.retry_after_frames);
    --in_flight_;
  }

  // The LOD cluster c draws when it wants LOD `wanted` (its active LOD by default;
  // an instance farther away wants a coarser one): that one if in video memory,
  // else the finest coarser one in video memory, else -1 (the CBH). Counts
  // unavailable events.
  int drawable_lod(std::uint32_t c) { return drawable_lod(c, static_cast<int>(continuous_[c])); }
  int drawable_lod(std::uint32_t c, int wanted) {
    for (int lod = wanted; lod < lods_; ++lod)
      if (state_[index(c, lod)].in_video) {
        stats_.unavailable += lod != wanted;
        return lod;
      }
    // The coarsest LOD is always drawable from the CBH: not an unavailable event there.
    stats_.unavailable += wanted != lods_ - 1;
    return -1;
  }
  // Call once per frame before the drawable_lod() calls.
  void begin_draw() { stats_.unavailable = 0; }

  bool in_system(std::uint32_t b) const { return state_[b].in_system; }
  bool in_video(std::uint32_t b) const { return state_[b].in_video; }
  bool loading(std::uint32_t b) const { return state_[b].loading; }
  int priority(std::uint32_t b) const { return state_[b].priority; }
  std::uint32_t index(std::uint32_t cluster, int lod) const {
    return cluster * std::uint32_t(lods_) + std::uint32_t(lod);
  }
  std::uint32_t cluster_of(std::uint32_t b) const { return b / std::uint32_t(lods_); }
  int lod_of(std::uint32_t b) const { return static_cast<int>(b % std::uint32_t(lods_)); }
  const ResidencyStats& stats() const { return stats_; }
  int loads_in_flight() const { return in_flight_; }
  std::uint64_t system_used() const { return system_used_; }
  std::uint64_t video_used() const { return video_used_; }

 private:
  struct BufferState {
    std::uint8_t priority = 0;
    bool in_system = false;
    bool in_video = false;
    bool loading = false;
    std::uint64_t last_wanted = 0;
    std::uint64_t retry_frame = 0;
  };

  // Higher priority first, then the more recently wanted, then lower ids.
  bool more_important(std::uint32_t a, std::uint32_t b) const {
    const BufferState &sa = state_[a], &sb = state_[b];
    if (sa.priority != sb.priority) return sa.priority > sb.priority;
    if (sa.last_wanted != sb.last_wanted) return sa.last_wanted > sb.last_wanted;
    return a < b;
  }
  void sort_by_importance(std::vector<std::uint32_t>& v) const {
    std::sort(v.begin(), v.end(), [this](std::uint32_t a, std::uint32_t b) { return more_important(a, b); });
  }

  // Frees room for `bytes` (on behalf of buffer `for_buffer`) by evicting resident
  // buffers strictly less important than it, least important first. False if
  // that cannot make enough room (nothing is evicted then).
  bool make_room(std::uint64_t& used, std::uint64_t budget, std::uint64_t bytes, std::uint32_t for_buffer, bool video) {
    if (used + bytes <= budget) return true;
    if (bytes > budget) return false;
    // Victims: resident (and not loading) buffers less important than for_buffer.
    std::uint64_t freeable = 0;
    victims_.clear();
    for (std::uint32_t b = 0; b < state_.size(); ++b) {
      const BufferState& s = state_[b];
      const bool resident = video ? s.in_video : (s.in_system && !s.loading);
      if (resident && more_important(for_buffer, b)) {
        victims_.push_back(b);
        freeable += video ? video_size_[b] : system_size_[b];
      }
    }
    if (used - std::min(used, freeable) + bytes > budget) return false;
    std::sort(victims_.begin(), victims_.end(),
              [this](std::uint32_t a, std::uint32_t b) { return more_important(b, a); });
    for (std::uint32_t b : victims_) {
      if (used + bytes <= budget) break;
      if (video) {
        state_[b].in_video = false;
        used -= video_size_[b];
        evict_video_.push_back(b);
        ++stats_.evicted_video;
      } else {
        state_[b].in_system = false;
        used -= system_size_[b];
        evict_system_.push_back(b);
        ++stats_.evicted_system;
      }
    }
    return true;
  }

  void refresh_stats() {
    stats_.system_bytes = system_used_;
    stats_.video_bytes = video_used_;
    std::fill(std::begin(stats_.resident_system), std::end(stats_.resident_system), 0u);
    std::fill(std::begin(stats_.resident_video), std::end(stats_.resident_video), 0u);
    for (const BufferState& s : state_) {
      stats_.resident_system[s.priority] += s.in_system;
      stats_.resident_video[s.priority] += s.in_video;
    }
  }

  ResidencyOptions options_;
  std::uint32_t clusters_ = 0;
  int lods_ = 0;
  std::uint64_t frame_ = 0;
  std::vector<std::uint64_t> system_size_, video_size_;
  std::vector<BufferState> state_;
  std::vector<float> continuous_;      // per cluster: the finest continuous LOD wanted at the last plan()
  std::vector<float> pending_lod_;     // ... and since then
  std::vector<std::uint8_t> pending_;  // per buffer: the highest priority wanted since the last plan()
  std::vector<std::uint32_t> loads_, uploads_, evict_system_, evict_video_, scratch_;
  std::vector<std::uint32_t> victims_;
  std::uint64_t system_used_ = 0, video_used_ = 0;
  int in_flight_ = 0;
  ResidencyStats stats_;
};

}  // namespace ictinus::streaming
