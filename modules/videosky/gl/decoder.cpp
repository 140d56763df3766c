// The decoder thread: VideoCapture -> ring of decoded frames.
#include <ictinus/videosky/decoder.hpp>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstring>

namespace ictinus::videosky {

Result<std::unique_ptr<FrameDecoder>> FrameDecoder::open(const std::filesystem::path& video, int frame_count, int size,
                                                         int capacity) {
  if (!std::filesystem::exists(video)) return make_error(video.string(), "no such video");
  if (frame_count < 1 || size < 1 || capacity < 2) return make_error(video.string(), "bad decoder parameters");
  {
    cv::VideoCapture probe(video.string(), cv::CAP_FFMPEG);
    if (!probe.isOpened()) return make_error(video.string(), "cannot decode the video");
  }
  std::unique_ptr<FrameDecoder> d(new FrameDecoder());
  d->video_ = video;
  d->frame_count_ = frame_count;
  d->size_ = size;
  d->capacity_ = capacity;
  d->thread_ = std::thread([raw = d.get()] { raw->run(); });
  return d;
}

FrameDecoder::~FrameDecoder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FrameDecoder::run() {
  cv::VideoCapture capture;
  cv::Mat frame;
  int next = 0;  // index of the frame capture.read() returns next
  std::uint64_t generation = 0;
  int start = 0;
  auto reopen = [&](int at) {
    capture.release();
    capture.open(video_.string(), cv::CAP_FFMPEG);
    next = 0;
    while (next < at && capture.grab()) ++next;
    return capture.isOpened() && next == at;
  };
  if (!reopen(0)) {
    std::lock_guard lock(mutex_);
    error_ = video_.string() + ": cannot decode the video";
    return;
  }
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || seek_to_ >= 0 || int(ring_.size()) < capacity_; });
      if (stop_) return;
      if (seek_to_ >= 0) {
        start = seek_to_;
        seek_to_ = -1;
        generation = generation_;
        lock.unlock();
        if (!reopen(start)) {
          std::lock_guard relock(mutex_);
          error_ = video_.string() + ": cannot seek to frame " + std::to_string(start);
          return;
        }
        continue;
      }
      generation = generation_;
    }
    if (next >= frame_count_ || !capture.read(frame)) {
      if (next == 0) {
        std::lock_guard lock(mutex_);
        error_ = video_.string() + ": the video has no frames";
        return;
      }
      if (!reopen(0)) {  // loop the sky
        std::lock_guard lock(mutex_);
        error_ = video_.string() + ": cannot reopen the video";
        return;
      }
      continue;
    }
    if (frame.cols != size_ || frame.rows != size_ || frame.type() != CV_8UC3) {
      std::lock_guard lock(mutex_);
      error_ = video_.string() + ": frame " + std::to_string(next) + " is " + std::to_string(frame.cols) + "x" +
               std::to_string(frame.rows) + ", the sidecar says " + std::to_string(size_);
      return;
    }
    DecodedFrame out;
    out.index = next++;
    out.width = frame.cols;
    out.height = frame.rows;
    {
      std::lock_guard lock(mutex_);
      if (!spare_.empty()) {
        out.bgr = std::move(spare_.back());
        spare_.pop_back();
      }
    }
    out.bgr.resize(std::size_t(frame.cols) * frame.rows * 3);
    for (int y = 0; y < frame.rows; ++y)
      std::memcpy(out.bgr.data() + std::size_t(y) * frame.cols * 3, frame.ptr(y), std::size_t(frame.cols) * 3);
    {
      std::lock_guard lock(mutex_);
      if (generation != generation_) continue;  // a seek came in while decoding
      ring_.push_back(std::move(out));
    }
    changed_.notify_all();
  }
}

std::optional<DecodedFrame> FrameDecoder::try_pop() {
  std::lock_guard lock(mutex_);
  if (ring_.empty()) return std::nullopt;
  DecodedFrame f = std::move(ring_.front());
  ring_.pop_front();
  changed_.notify_all();
  return f;
}

std::optional<DecodedFrame> FrameDecoder::pop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [&] { return !ring_.empty() || !error_.empty(); }) || ring_.empty())
    return std::nullopt;
  DecodedFrame f = std::move(ring_.front());
  ring_.pop_front();
  lock.unlock();
  changed_.notify_all();
  return f;
}

void FrameDecoder::seek(int frame) {
  {
    std::lock_guard lock(mutex_);
    for (auto& f : ring_) spare_.push_back(std::move(f.bgr));
    ring_.clear();
    seek_to_ = std::clamp(frame, 0, frame_count_ - 1);
    ++generation_;
  }
  changed_.notify_all();
}

void FrameDecoder::recycle(DecodedFrame&& frame) {
  std::lock_guard lock(mutex_);
  if (spare_.size() < std::size_t(capacity_)) spare_.push_back(std::move(frame.bgr));
}

std::string FrameDecoder::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace ictinus::videosky
