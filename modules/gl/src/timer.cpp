#include <ictinus/gl/timer.hpp>

namespace ictinus::gl {

void GpuTimer::begin(std::int64_t frame) {
  Slot& slot = slots_[next_];
  if (slot.pending) return;  // ring full: skip this frame rather than wait
  if (!slot.begin) {
    slot.begin = Query::create(GL_TIMESTAMP);
    slot.end = Query::create(GL_TIMESTAMP);
  }
  glQueryCounter(slot.begin.id(), GL_TIMESTAMP);
  slot.frame = frame;
  active_ = next_;
  next_ = (next_ + 1) % kRing;
}

void GpuTimer::end() {
  if (active_ < 0) return;
  glQueryCounter(slots_[active_].end.id(), GL_TIMESTAMP);
  slots_[active_].pending = true;
  active_ = -1;
}

void GpuTimer::collect(std::vector<Sample>& out) {
  // Oldest first: the ring is in submission order starting at next_.
  for (int i = 0; i < kRing; ++i) {
    Slot& slot = slots_[(next_ + i) % kRing];
    if (!slot.pending || !slot.end.available()) continue;
    out.push_back({slot.frame, static_cast<double>(slot.end.result() - slot.begin.result()) * 1e-6});
    slot.pending = false;
  }
}

void GpuTimer::finish(std::vector<Sample>& out) {
  for (int i = 0; i < kRing; ++i) {
    Slot& slot = slots_[(next_ + i) % kRing];
    if (!slot.pending) continue;
    out.push_back({slot.frame, static_cast<double>(slot.end.result() - slot.begin.result()) * 1e-6});
    slot.pending = false;
  }
}

}  // namespace ictinus::gl
