// ictinus/occlusion/two_pass.hpp: the bookkeeping of two-pass occlusion culling,
// GL-free (GlTwoPassCuller, gl_two_pass.hpp, adds the depth pyramid). Runtime header:
// core only.
//
// Each frame the caller names its candidates (the clusters in the frustum, say):
//   1. begin_frame(candidates) returns those that were visible last frame: the caller
//      draws them;
//   2. the caller tests every candidate against the depth those draws left (a depth
//      pyramid: depth_pyramid.hpp) and hands end_frame() one flag per candidate, in
//      begin_frame()'s order; end_frame() returns the candidates that are visible and
//      were not drawn yet: the caller draws them too, and they are drawn first next frame.
//
// So what was hidden last frame and shows now is drawn in the second pass: no frame
// shows a hole, however far the camera moved. A candidate that the test hides is
// not drawn first next frame, even if it was drawn first this frame; a cluster that was
// no candidate last frame (outside the frustum, say) is tested before it is drawn.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace ictinus::occlusion {

struct TwoPassCounts {
  std::uint32_t candidates = 0;
  std::uint32_t first = 0;   // drawn in the first pass: visible last frame
  std::uint32_t second = 0;  // drawn in the second pass: visible now, hidden (or no candidate) last frame
  std::uint32_t hidden = 0;  // candidates the test hid (some of them drawn in the first pass)
};

class TwoPassVisibility {
 public:
  // Clusters are numbered 0 .. cluster_count - 1; a frame's candidates are distinct.
  explicit TwoPassVisibility(std::size_t cluster_count) : visible_frame_(cluster_count, 0) {}

  // Step 1: the candidates that were visible last frame (valid until the next call).
  std::span<const std::uint32_t> begin_frame(std::span<const std::uint32_t> candidates) {
    ++frame_;
    candidates_.assign(candidates.begin(), candidates.end());
    first_.clear();
    counts_ = {.candidates = static_cast<std::uint32_t>(candidates.size())};
    for (std::uint32_t c : candidates)
      if (drawn_first(c)) first_.push_back(c);
    counts_.first = static_cast<std::uint32_t>(first_.size());
    return first_;
  }

  // This frame's candidates, in begin_frame()'s order: what step 2 tests.
  std::span<const std::uint32_t> candidates() const { return candidates_; }

  // Step 2: `visible` holds one flag per candidate (0: hidden). Returns the visible
  // candidates not drawn in the first pass (valid until the next call).
  std::span<const std::uint32_t> end_frame(std::span<const std::uint8_t> visible) {
    second_.clear();
    for (std::size_t i = 0; i < candidates_.size(); ++i) {
      const std::uint32_t c = candidates_[i];
      const bool shown = i >= visible.size() || visible[i] != 0;  // no flag: untested, so visible
      if (!shown) {
        ++counts_.hidden;
        continue;
      }
      if (!drawn_first(c)) second_.push_back(c);
      visible_frame_[c] = frame_;  // after drawn_first(c): a candidate comes once
    }
    counts_.second = static_cast<std::uint32_t>(second_.size());
    return second_;
  }

  // Whether cluster `c` was visible in the last end_frame().
  bool visible(std::uint32_t c) const { return visible_frame_[c] == frame_; }
  const TwoPassCounts& counts() const { return counts_; }

 private:
  // Visible last frame: drawn in this frame's first pass (until end_frame() marks it visible now).
  bool drawn_first(std::uint32_t c) const { return visible_frame_[c] + 1 == frame_; }
  std::vector<std::uint64_t> visible_frame_;  // per cluster: the last frame it was visible in (0: never)
  std::uint64_t frame_ = 1;                   // the first begin_frame() makes it 2: no cluster's last frame
  std::vector<std::uint32_t> candidates_, first_, second_;
  TwoPassCounts counts_;
};

}  // namespace ictinus::occlusion
