// ictinus/gl/capture.hpp: reading a framebuffer back into an Image8 and writing
// frames to PNG files or an MP4 video (OpenCV's VideoWriter, FFmpeg back end).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>

#include <filesystem>
#include <memory>

namespace ictinus::gl {

// RGBA8 pixels of `framebuffer`'s colour, rows top to bottom (GL's are bottom up).
// Waits for rendering to finish: capture is for output, not for the frame loop.
Image8 read_pixels(const Framebuffer& framebuffer);

// Writes RGB(A) frames of one size to an .mp4 (MPEG-4 part 2, 'mp4v'), under a
// temporary name (core/output_file.hpp) until finish(): a writer destroyed
// without finish() leaves no file, and the video that was there stays.
class VideoWriter {
 public:
  static Result<std::unique_ptr<VideoWriter>> open(const std::filesystem::path& path, int width, int height,
                                                   double fps = 30.0);
  ~VideoWriter();
  Result<void> write(const Image8& frame);  // must have the size given to open()
  Result<void> finish();                    // closes the video and renames it into place
  int frames_written() const { return frames_; }

 private:
  VideoWriter() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<OutputFile> output_;
  int width_ = 0;
  int height_ = 0;
  int frames_ = 0;
};

}  // namespace ictinus::gl
