// streaming_bake (private): the chunk codecs, one file each, and the one place
// that chains them (chunk_codec.cpp). A chunk's codec byte (kCodec* flags) says
// which were applied; decoding undoes them in reverse: zstd, then meshoptimizer's
// vertex or index codec, then quantization or texel prediction.
#pragma once

#include "../format.hpp"

#include <ictinus/core/result.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace ictinus::streaming::detail {

// ---- zstd.cpp ------------------------------------------------------------------
// Empty on failure (the caller keeps another encoding).
std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level);
// One frame of at most `limit` decoded bytes; the error is the problem alone ("bad zstd frame").
Result<std::vector<std::byte>> zstd_decompress(std::span<const std::byte> stored, std::uint64_t limit);

// ---- meshopt.cpp: meshoptimizer's vertex and index buffer codecs ---------------
std::vector<std::byte> meshopt_encode_vertices(std::span<const std::byte> raw, std::size_t count, std::size_t stride);
std::vector<std::byte> meshopt_encode_indices(std::span<const std::uint32_t> indices);
bool meshopt_decode_vertices(std::span<const std::byte> encoded, std::size_t count, std::size_t stride,
                             std::span<std::byte> out);
bool meshopt_decode_indices(std::span<const std::byte> encoded, std::size_t count, std::span<std::byte> out);

// ---- quantize.cpp: kCodecQuantized (WriteOptions::quantize) ---------------------
inline constexpr std::size_t kQuantizedVertexBytes = 16;  // 3 x 21-bit position, octahedral normal, 2 x 16-bit UV
inline constexpr std::size_t kQuantizedAmbientBytes = 8;  // octahedral bent normal, 16-bit AO

// One quantizer per cluster: the mesh's position grid (shared by every cluster)
// and the cluster's UV grid (shared by all its LODs). Decoding is a fixed float
// expression of the stored integers, so equal inputs decode to equal floats.
class Quantizer {
 public:
  Quantizer(const Aabb& bounds, vec2 uv_min, vec2 uv_max);
  // kVertexBytes records <-> kQuantizedVertexBytes records (`out` sized by the caller).
  void encode_vertices(std::span<const std::byte> vertices, std::span<std::byte> out) const;
  void decode_vertices(std::span<const std::byte> quantized, std::span<std::byte> out) const;
  // kAmbientBytes records <-> kQuantizedAmbientBytes records; no grid involved.
  static void encode_ambient(std::span<const std::byte> ambient, std::span<std::byte> out);
  static void decode_ambient(std::span<const std::byte> quantized, std::span<std::byte> out);

 private:
  vec3 origin_{0.0f}, step_{0.0f};
  vec2 uv_origin_{0.0f}, uv_step_{0.0f};
};

// ---- texel_predict.cpp: kCodecTexelPredict -------------------------------------
// Interleaved texels -> planar residuals (`forward`), or back. Both spans hold
// layout.bytes() bytes.
void texel_filter(std::span<const std::byte> in, const TexelLayout& layout, std::span<std::byte> out, bool forward);

// ---- chunk_codec.cpp: the chain ------------------------------------------------
struct CodecContext {
  const Quantizer* quantizer = nullptr;  // vertex chunks of a quantized package
  const TexelLayout* texels = nullptr;   // texture chunks: the layout texel prediction works on
};
struct Encoded {
  std::vector<std::byte> stored;
  std::uint8_t codec = 0;
};
// The smallest encoding of one chunk's `raw` bytes that `options` allow.
Encoded encode_chunk(std::span<const std::byte> raw, ChunkKind kind, std::uint32_t count, const WriteOptions& options,
                     const CodecContext& context);
// Undoes `entry.codec` on its verified stored bytes. The error is the problem
// alone ("corrupt vertex codec data"); the caller names the file and the chunk.
Result<std::vector<std::byte>> decode_chunk(std::vector<std::byte> stored, const ChunkEntry& entry,
                                            const CodecContext& context);

}  // namespace ictinus::streaming::detail
