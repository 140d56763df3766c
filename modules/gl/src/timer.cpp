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

void PassTimer::begin() {
  passes_.clear();
  if (queries_.empty()) queries_.push_back(Query::create(GL_TIMESTAMP));
  glQueryCounter(queries_[0].id(), GL_TIMESTAMP);
}

void PassTimer::mark(std::string pass) {
  passes_.push_back(std::move(pass));
  if (queries_.size() <= passes_.size()) queries_.push_back(Query::create(GL_TIMESTAMP));
  glQueryCounter(queries_[passes_.size()].id(), GL_TIMESTAMP);
}

std::vector<std::pair<std::string, double>> PassTimer::end() {
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t i = 0; i < passes_.size(); ++i)
    out.emplace_back(passes_[i], static_cast<double>(queries_[i + 1].result() - queries_[i].result()) * 1e-6);
  return out;
}

}  // namespace ictinus::gl
