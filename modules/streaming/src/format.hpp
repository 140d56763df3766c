// streaming_bake (private): the .ipb layout shared by the writer and the reader:
// constants and the texture chunks' texel layouts.
#pragma once

#include <ictinus/core/bytes.hpp>
#include <ictinus/streaming/package.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace ictinus::streaming::detail {

inline constexpr char kMagic[4] = {'I', 'P', 'B', 'S'};
inline constexpr std::size_t kHeaderBytes = 48;
// No decoded chunk is larger than this; a TOC claiming more is corrupt.
inline constexpr std::uint32_t kMaxRawBytes = 1u << 30;
// The largest cluster texture side a package holds (8192^2 x 8 B = 512 MiB a chunk).
inline constexpr int kMaxTextureSize = 8192;
// A cluster texture's LOD 0 side: a power of two, at least one texel at the
// coarsest of `lod_count` LODs, at most kMaxTextureSize.
inline bool valid_texture_side(std::int64_t side, int lod_count) {
  return side >= (std::int64_t{1} << (lod_count - 1)) && side <= kMaxTextureSize && (side & (side - 1)) == 0;
}
inline constexpr std::uint32_t kMetaHasUvs = 1, kMetaHasTextures = 2, kMetaHasOcclusion = 4, kMetaHasFrame = 8;
inline constexpr unsigned kKnownCodecs =
    kCodecZstd | kCodecMeshoptVertex | kCodecMeshoptIndex | kCodecQuantized | kCodecTexelPredict;

// How a texture chunk's raw bytes are laid out: `images` images of width x height
// interleaved texels of `channels` bytes, one after the other.
struct TexelLayout {
  std::size_t width = 0, height = 0, channels = 0, images = 0;
  bool colour_first = false;  // image 0 is RGB(A) colour (texel prediction's subtract green applies)
  std::size_t bytes() const { return width * height * channels * images; }
};

// Side of a (cluster, LOD) occlusion texture: half the colour texture's.
inline int occlusion_side(int size, int lod) { return (size >> lod) / 2; }

// The layouts of the two texture chunk kinds (and of the CBH atlas: texture_layout(side, 0)).
inline TexelLayout texture_layout(int size, int lod) {
  const auto side = static_cast<std::size_t>(size >> lod);
  return {side, side, 4, 2, /*colour_first=*/true};
}
inline TexelLayout occlusion_layout(int size, int lod, int channels) {
  const auto side = static_cast<std::size_t>(occlusion_side(size, lod));
  return {side, side, static_cast<std::size_t>(channels), 1};
}

inline bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace ictinus::streaming::detail
