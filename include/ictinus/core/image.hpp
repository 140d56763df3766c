// ictinus/core/image.hpp: one image type for every pixel format the SDK reads,
// and the readers and writers for the formats it meets: OpenEXR (all compressions
// the library supports, DWAB included), Radiance .hdr, PNG and JPEG.
//
// Layout: rows top to bottom, pixels left to right, channels interleaved in RGBA
// order (never BGR); `channels` is 1 (gray), 3 (RGB) or 4 (RGBA).
#pragma once

#include <ictinus/core/result.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace ictinus {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<T> pixels;  // width * height * channels values

  Image() = default;
  Image(int w, int h, int c, T fill = T{}) : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}

  bool empty() const { return pixels.empty(); }
  std::size_t index(int x, int y, int c = 0) const { return (std::size_t(y) * width + x) * channels + c; }
  T& at(int x, int y, int c = 0) { return pixels[index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
};

using ImageF = Image<float>;         // linear HDR values
using Image8 = Image<std::uint8_t>;  // 8-bit, as stored (sRGB for photographs)

// Reads an image as floats. EXR and .hdr give linear values as stored; PNG/JPEG
// give value / 255 (no sRGB decoding: that is the caller's choice). An EXR must
// have R, G and B channels (A optional) or a single Y channel; anything else is an
// error that names the missing channels.
// Errors: missing or unreadable file, unknown extension, corrupt data.
Result<ImageF> load_image_float(const std::filesystem::path& path);

// Reads a PNG or JPEG as 8-bit.
Result<Image8> load_image_8bit(const std::filesystem::path& path);

// Writes PNG (8-bit) and EXR (half-float RGB/RGBA, ZIP compression). Creates no
// folders: the parent must exist.
Result<void> save_png(const std::filesystem::path& path, const Image8& image);
Result<void> save_exr(const std::filesystem::path& path, const ImageF& image);

}  // namespace ictinus
