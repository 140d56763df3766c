// ictinus/videosky/decoder.hpp: the playback side's decoder thread (the talk: "video
// is decompressed on the fly in its own thread"). Tier videosky_gl, the
// player's (OpenCV videoio); it makes no GL call itself.
//
// A FrameDecoder owns one thread that reads the video sequentially (OpenCV
// VideoCapture, FFmpeg) into a ring of `capacity` frames and waits while the ring is
// full; after the last frame it starts again at frame 0 (a looping sky). The render
// thread takes frames out with try_pop() (never blocks) or pop() (waits up to a
// timeout: for captures and tests). seek() drops the ring and restarts decoding at
// a frame (by reopening the video and skipping: H.264 in MP4 has no reliable
// frame-accurate seek through VideoCapture).
#pragma once

#include <ictinus/core/result.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace ictinus::videosky {

// One decoded frame: `index` in the video, pixels BGR (OpenCV's order, what
// glTextureSubImage3D takes as GL_BGR), rows top to bottom, tightly packed.
struct DecodedFrame {
  int index = -1;
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
};

class FrameDecoder {
 public:
  // Opens the video (a path the caller checked against its sidecar) and starts the
  // thread. `frame_count` and `size`: what the sidecar says; a decoded frame of
  // another size stops the thread with an error (error()).
  static Result<std::unique_ptr<FrameDecoder>> open(const std::filesystem::path& video, int frame_count, int size,
                                                    int capacity = 8);
  ~FrameDecoder();
  FrameDecoder(const FrameDecoder&) = delete;
  FrameDecoder& operator=(const FrameDecoder&) = delete;

  std::optional<DecodedFrame> try_pop();
  std::optional<DecodedFrame> pop(std::chrono::milliseconds timeout);
  // Drops the ring; decoding continues at `frame` (0 <= frame < frame_count).
  void seek(int frame);
  // Returns a frame's buffer for reuse (avoids an allocation per frame).
  void recycle(DecodedFrame&& frame);
  // Empty while healthy; the reason the thread stopped otherwise.
  std::string error() const;
  int frame_count() const { return frame_count_; }

 private:
  FrameDecoder() = default;
  void run();

  std::filesystem::path video_;
  int frame_count_ = 0, size_ = 0, capacity_ = 8;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<DecodedFrame> ring_;
  std::vector<std::vector<std::uint8_t>> spare_;
  int seek_to_ = -1;
  std::uint64_t generation_ = 0;  // bumped by seek(): frames decoded before it are dropped
  bool stop_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace ictinus::videosky
