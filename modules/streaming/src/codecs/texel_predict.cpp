// streaming_bake: texel prediction (kCodecTexelPredict) for texture chunks.
// Texels split into planes (one per channel, per image; the colour image's red and
// blue first made differences from its green, WebP lossless's "subtract green") and
// each texel replaced by its difference from the LOCO-I median predictor of its
// left, upper and upper-left neighbours (Weinberger et al. 2000, "The LOCO-I
// lossless image compression algorithm"), mod 256: lossless, and smooth texture
// turns into runs of small values that zstd packs tightly.
#include "codecs.hpp"

#include <algorithm>

namespace ictinus::streaming::detail {
namespace {

// LOCO-I's median edge detector: the median of left, up and left + up - upleft.
std::uint8_t med_predict(int left, int up, int up_left) {
  if (up_left >= std::max(left, up)) return static_cast<std::uint8_t>(std::min(left, up));
  if (up_left <= std::min(left, up)) return static_cast<std::uint8_t>(std::max(left, up));
  return static_cast<std::uint8_t>(left + up - up_left);
}

// The prediction of texel (x, y) of one channel plane from its already decoded
// neighbours; the first row predicts from the left, the first column from above.
template <class Get>
std::uint8_t predict(const Get& get, std::size_t x, std::size_t y) {
  if (y == 0) return x == 0 ? 0 : get(x - 1, y);
  if (x == 0) return get(x, y - 1);
  return med_predict(get(x - 1, y), get(x, y - 1), get(x - 1, y - 1));
}

// Interleaved texels -> planar residuals (`forward`), or back. Both spans hold
// layout.bytes() bytes. The decoder predicts from texels it has already restored,
// the encoder from the originals: the same values, so the round trip is exact.
// Image 0 of a texture chunk is colour: its red and blue minus its green (mod 256),
// the "subtract green" transform of lossless image codecs (WebP lossless), leaves
// the chroma, which the marble-like albedo of a scan barely has. `sign` -1 applies
// it, +1 undoes it.
void subtract_green(std::span<std::byte> texels, const TexelLayout& layout, int sign) {
  if (!layout.colour_first || layout.channels < 3) return;
  const std::size_t texel_count = layout.width * layout.height;
  for (std::size_t i = 0; i < texel_count; ++i) {
    std::byte* t = texels.data() + i * layout.channels;
    const int green = std::to_integer<int>(t[1]);
    t[0] = std::byte(static_cast<std::uint8_t>(std::to_integer<int>(t[0]) + sign * green));
    t[2] = std::byte(static_cast<std::uint8_t>(std::to_integer<int>(t[2]) + sign * green));
  }
}

}  // namespace

void texel_filter(std::span<const std::byte> in, const TexelLayout& layout, std::span<std::byte> out, bool forward) {
  std::vector<std::byte> decorrelated;
  if (forward && layout.colour_first) {
    decorrelated.assign(in.begin(), in.end());
    subtract_green(decorrelated, layout, -1);
    in = decorrelated;
  }
  const std::size_t plane = layout.width * layout.height;
  std::size_t planar = 0;
  for (std::size_t image = 0; image < layout.images; ++image)
    for (std::size_t c = 0; c < layout.channels; ++c) {
      const std::size_t base = image * plane * layout.channels + c;
      const std::span<const std::byte> texels = forward ? in : std::span<const std::byte>(out);
      auto get = [&](std::size_t x, std::size_t y) {
        return std::to_integer<std::uint8_t>(texels[base + (y * layout.width + x) * layout.channels]);
      };
      for (std::size_t y = 0; y < layout.height; ++y)
        for (std::size_t x = 0; x < layout.width; ++x, ++planar) {
          const std::size_t at = base + (y * layout.width + x) * layout.channels;
          const std::uint8_t p = predict(get, x, y);
          if (forward)
            out[planar] = std::byte(static_cast<std::uint8_t>(std::to_integer<std::uint8_t>(in[at]) - p));
          else
            out[at] = std::byte(static_cast<std::uint8_t>(std::to_integer<std::uint8_t>(in[planar]) + p));
        }
    }
  if (!forward) subtract_green(out, layout, +1);
}

}  // namespace ictinus::streaming::detail
