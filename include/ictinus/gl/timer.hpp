// ictinus/gl/timer.hpp: GPU time of a span of commands, through pairs of
// GL_TIMESTAMP queries in a ring, read only once the GPU has them: measuring never
// stalls the frame (nothing in the frame loop blocks). Results arrive a few frames late,
// tagged with the frame they measured. (Timestamps rather than GL_TIME_ELAPSED:
// llvmpipe starts its first elapsed-time query at zero, reporting the uptime.)
#pragma once

#include <ictinus/gl/objects.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ictinus::gl {

class GpuTimer {
 public:
  struct Sample {
    std::int64_t frame;
    double milliseconds;
  };

  // `begin(frame)` ... `end()` brackets one frame's commands. If every query of the
  // ring is still in flight, that frame is not measured (no wait).
  void begin(std::int64_t frame);
  void end();

  // Appends every result that has become available, oldest first; never waits.
  void collect(std::vector<Sample>& out);
  // Waits for all queries in flight: for the end of a run only.
  void finish(std::vector<Sample>& out);

 private:
  static constexpr int kRing = 8;
  struct Slot {
    Query begin;
    Query end;
    std::int64_t frame = -1;
    bool pending = false;
  };
  std::array<Slot, kRing> slots_;
  int next_ = 0;
  int active_ = -1;
};

// GPU time per pass of one frame, for timing runs: a GL_TIMESTAMP query where
// each pass ends, read when the frame ends, which waits for the GPU (unlike
// GpuTimer: it serializes the frame with the GPU, so keep it behind a flag).
//
//   timer.begin();  ...shadow map...  timer.mark("shadow_map");  ...  auto ms = timer.end();
class PassTimer {
 public:
  void begin();
  // The pass since the last mark (or begin) is `pass`.
  void mark(std::string pass);
  // Each pass's milliseconds, in order; waits for the queries.
  std::vector<std::pair<std::string, double>> end();

 private:
  std::vector<Query> queries_;  // [0] at begin, [i] where pass i - 1 ends; reused
  std::vector<std::string> passes_;
};

}  // namespace ictinus::gl
