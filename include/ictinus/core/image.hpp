// ictinus/core/image.hpp: one image type for every pixel format the SDK reads.
// Its readers and writers are core_io's (ictinus/core/image_io.hpp).
//
// Layout: rows top to bottom, pixels left to right, channels interleaved in RGBA
// order (never BGR); `channels` is 1 (gray), 3 (RGB) or 4 (RGBA).
#pragma once

#include <cstddef>
#include <cstdint>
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

}  // namespace ictinus
