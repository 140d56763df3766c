// ictinus/core/image.hpp: one image type for every pixel format the SDK reads.
// Its readers and writers are core_io's (ictinus/core/image_io.hpp).
//
// Layout: rows top to bottom, pixels left to right, channels interleaved in RGBA
// order (never BGR); `channels` is 1 (gray), 3 (RGB) or 4 (RGBA).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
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

// The PSNR (dB) of `b` against `a`, over the RGB channels of two 8-bit images of one
// size and 3 or 4 channels: 10 log10(255^2 / MSE); +infinity where they are equal.
inline double psnr_rgb(const Image8& a, const Image8& b) {
  double squared = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
        squared += d * d;
      }
  const double mse = squared / (3.0 * double(a.width) * double(a.height));
  return mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
}

// How many pixels of two images of one size differ by more than `tolerance` in any of
// R, G, B: "wrong" pixels, where the PSNR would average a hole away.
inline std::size_t pixels_off_by_more_than(const Image8& a, const Image8& b, int tolerance) {
  std::size_t off = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      bool wrong = false;
      for (int c = 0; c < 3; ++c) wrong |= std::abs(int(a.at(x, y, c)) - int(b.at(x, y, c))) > tolerance;
      off += wrong;
    }
  return off;
}

}  // namespace ictinus
