// ictinus/streaming/lod_control.hpp: automatic LOD control. Runtime header.
//
// The talk, "Automatic LOD control": k and s are "slowly adjusted" to remain within
// system memory, video memory, frame rate ("less stable") and the maximum band
// size. Here each bound gives a pressure (wanted / allowed); the largest decides:
// above 1 the bands shrink (k *= 1 - rate: coarser), below `relax` they grow
// (k *= 1 + rate: finer), in between nothing moves. That dead band is the
// hysteresis: as long as one step changes the wanted memory by less than the
// band's width (memory ~ 1/k^2 on a surface, so 2 rate < 1 - relax), the
// controller settles instead of oscillating. k never goes below what keeps the
// no-pop proof (2 r <= (1 - s) k); when memory still does not fit there, s
// shrinks (which lowers that bound), and s recovers first when there is room.
//
// The maximum band size is a bound of the same kind (pressure k / max_k), so that
// detail the screen cannot show is not drawn however much memory there is:
// LodBands::screen_k() (core/lod.hpp) derives it from LOD 0's edge length and the camera.
#pragma once

#include <ictinus/core/lod.hpp>

#include <algorithm>
#include <cmath>

namespace ictinus::streaming {

struct LodControlOptions {
  std::uint64_t system_budget = 0;  // 0: not a bound
  std::uint64_t video_budget = 0;
  float target_ms = 0.0f;           // 0: frame time is not a bound
  float max_k = 1e30f;              // the maximum band size (k: LOD 0's band); LodController::set_max_k
  float max_cluster_radius = 0.0f;  // from the package: bounds k from below
  float rate = 0.02f;               // relative change per frame
  float relax = 0.9f;               // below this pressure the bands grow
  float min_s = 0.1f, max_s = 0.5f;
};

struct LodDemand {
  std::uint64_t system_bytes = 0;  // what the current bands want in system memory (priorities 1-3)
  std::uint64_t video_bytes = 0;   // ... and in video memory (priorities 2-3)
  float frame_ms = 0.0f;
};

class LodController {
 public:
  explicit LodController(const LodControlOptions& options, LodBands start) : options_(options), bands_(start) {
    clamp();
  }

  // One frame's adjustment; returns the bands to use next frame.
  const LodBands& update(const LodDemand& demand) {
    const float p = pressure(demand);
    last_pressure_ = p;
    if (p > 1.0f) {
      const float k_floor = LodBands::min_k(options_.max_cluster_radius, bands_.s);
      if (bands_.k * (1.0f - options_.rate) >= k_floor || bands_.s <= options_.min_s)
        bands_.k *= 1.0f - options_.rate;
      else
        bands_.s = std::max(options_.min_s, bands_.s * (1.0f - options_.rate));
    } else if (p < options_.relax) {
      if (bands_.s < options_.max_s)
        bands_.s = std::min(options_.max_s, bands_.s * (1.0f + options_.rate));
      else
        bands_.k *= 1.0f + options_.rate;
    }
    clamp();
    return bands_;
  }

  // The maximum band size from now on (the screen's bound moves with the field of view).
  void set_max_k(float max_k) { options_.max_k = max_k; }
  // Moves the bands to the maximum band size at once, not by `rate` a frame, finer
  // or coarser: k to max_k, s as large as the no-pop floor then allows (max_s at
  // most, min_s at least; below the floor at min_s, k stops there). For a view where
  // nothing drawn before could pop: the first, or after a camera cut (where a caller
  // may well only let it go coarser, leaving finer to the memory bounds).
  void jump_to_max_k() {
    // The floor 2 r pad / (1 - s) meets max_k at s = 1 - 2 r pad / max_k.
    const float floor_at_zero = LodBands::min_k(options_.max_cluster_radius, 0.0f);
    bands_.s = std::min(options_.max_s, 1.0f - floor_at_zero / options_.max_k);
    bands_.k = options_.max_k;
    clamp();
  }

  const LodBands& bands() const { return bands_; }
  float last_pressure() const { return last_pressure_; }

  float pressure(const LodDemand& d) const {
    float p = 0.0f;
    if (options_.system_budget) p = std::max(p, float(double(d.system_bytes) / double(options_.system_budget)));
    if (options_.video_budget) p = std::max(p, float(double(d.video_bytes) / double(options_.video_budget)));
    if (options_.target_ms > 0.0f) p = std::max(p, d.frame_ms / options_.target_ms);
    return std::max(p, bands_.k / options_.max_k);
  }

 private:
  void clamp() {
    bands_.s = std::clamp(bands_.s, options_.min_s, options_.max_s);
    const float k_floor = LodBands::min_k(options_.max_cluster_radius, bands_.s);
    bands_.k = std::clamp(bands_.k, k_floor, std::max(k_floor, options_.max_k));
  }

  LodControlOptions options_;
  LodBands bands_;
  float last_pressure_ = 0.0f;
};

}  // namespace ictinus::streaming
