#include <ictinus/gl/capture.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstring>

namespace ictinus::gl {

Image8 read_pixels(const Framebuffer& framebuffer) {
  Image8 image(framebuffer.width(), framebuffer.height(), 4);
  const std::size_t row = std::size_t(image.width) * 4;
  std::vector<std::uint8_t> bottom_up(row * image.height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(framebuffer.color_texture(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(bottom_up.size()),
                    bottom_up.data());
  for (int y = 0; y < image.height; ++y)
    std::memcpy(&image.pixels[row * y], &bottom_up[row * (image.height - 1 - y)], row);
  return image;
}

struct VideoWriter::Impl {
  cv::VideoWriter writer;
};

Result<std::unique_ptr<VideoWriter>> VideoWriter::open(const std::filesystem::path& path, int width, int height,
                                                       double fps) {
  std::unique_ptr<VideoWriter> v(new VideoWriter());
  v->impl_ = std::make_unique<Impl>();
  v->output_ = std::make_unique<OutputFile>(path);
  v->width_ = width;
  v->height_ = height;
  try {
    v->impl_->writer.open(v->output_->temporary().string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                          fps, cv::Size(width, height));
  } catch (const cv::Exception& e) {
    return Error{path.string() + ": cannot open video for writing: " + e.what()};
  }
  if (!v->impl_->writer.isOpened())
    return Error{path.string() +
                 ": cannot open video for writing (is OpenCV built with FFmpeg, and the folder writable?)"};
  return v;
}

VideoWriter::~VideoWriter() {
  if (impl_) impl_->writer.release();
}

Result<void> VideoWriter::finish() {
  impl_->writer.release();
  return output_->commit();
}

Result<void> VideoWriter::write(const Image8& frame) {
  if (frame.width != width_ || frame.height != height_ || (frame.channels != 3 && frame.channels != 4))
    return Error{output_->path().string() + ": frame " + std::to_string(frames_) + " is " +
                 std::to_string(frame.width) + "x" + std::to_string(frame.height) + "x" +
                 std::to_string(frame.channels) + ", video is " + std::to_string(width_) + "x" +
                 std::to_string(height_) + " RGB(A)"};
  const cv::Mat rgba(frame.height, frame.width, frame.channels == 4 ? CV_8UC4 : CV_8UC3,
                     const_cast<std::uint8_t*>(frame.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, frame.channels == 4 ? cv::COLOR_RGBA2BGR : cv::COLOR_RGB2BGR);
  impl_->writer.write(bgr);
  ++frames_;
  return {};
}

}  // namespace ictinus::gl
