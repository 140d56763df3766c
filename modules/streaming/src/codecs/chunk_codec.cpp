// streaming_bake: the codec chain of one chunk. Encoding keeps the smallest of
// zstd alone and (where the kind has one) a pre-codec then zstd; decoding undoes
// the codec byte's stages in reverse.
#include "codecs.hpp"

namespace ictinus::streaming::detail {
namespace {

bool is_vertices(ChunkKind kind) { return kind == ChunkKind::kFineVertices || kind == ChunkKind::kCoarseVertices; }
bool is_ambient(ChunkKind kind) { return kind == ChunkKind::kAmbient || kind == ChunkKind::kAmbientCoarse; }

// The smaller of zstd alone and texel prediction then zstd, for a texture chunk.
Encoded encode_texels(std::span<const std::byte> raw, const TexelLayout& layout, const WriteOptions& options) {
  std::vector<std::byte> best = zstd_compress(raw, options.zstd_level);
  if (!options.texel_prediction || raw.empty()) return {best, kCodecZstd};
  std::vector<std::byte> planar(raw.size());
  texel_filter(raw, layout, planar, /*forward=*/true);
  std::vector<std::byte> predicted = zstd_compress(planar, options.zstd_level);
  if (!predicted.empty() && predicted.size() < best.size())
    return {predicted, std::uint8_t(kCodecZstd | kCodecTexelPredict)};
  return {best, kCodecZstd};
}

}  // namespace

Encoded encode_chunk(std::span<const std::byte> raw, ChunkKind kind, std::uint32_t count, const WriteOptions& options,
                     const CodecContext& context) {
  if (context.texels) return encode_texels(raw, *context.texels, options);
  const bool vertices = is_vertices(kind), ambient = is_ambient(kind);
  std::uint8_t base = 0;
  std::vector<std::byte> quantized;
  std::size_t stride = ambient ? kAmbientBytes : kVertexBytes;
  if (options.quantize && (ambient || (vertices && context.quantizer))) {
    stride = ambient ? kQuantizedAmbientBytes : kQuantizedVertexBytes;
    quantized.resize(std::size_t{count} * stride);
    if (ambient)
      Quantizer::encode_ambient(raw, quantized);
    else
      context.quantizer->encode_vertices(raw, quantized);
    raw = quantized;
    base = kCodecQuantized;
  }
  std::vector<std::byte> best = zstd_compress(raw, options.zstd_level);
  const auto codec = std::uint8_t(base | kCodecZstd);
  if (!options.meshopt_codecs || count == 0) return {best, codec};
  std::vector<std::byte> pre;
  std::uint8_t pre_codec = 0;
  if (vertices || ambient) {
    pre = meshopt_encode_vertices(raw, count, stride);
    pre_codec = kCodecMeshoptVertex;
  } else if (kind == ChunkKind::kIndices && count % 3 == 0) {
    pre = meshopt_encode_indices({reinterpret_cast<const std::uint32_t*>(raw.data()), count});
    pre_codec = kCodecMeshoptIndex;
  }
  if (pre.empty()) return {best, codec};
  std::vector<std::byte> both = zstd_compress(pre, options.zstd_level);
  if (!both.empty() && both.size() < best.size()) return {both, std::uint8_t(base | kCodecZstd | pre_codec)};
  return {best, codec};
}

Result<std::vector<std::byte>> decode_chunk(std::vector<std::byte> data, const ChunkEntry& e,
                                            const CodecContext& context) {
  if (e.codec & kCodecZstd) {
    // The meshopt codecs' output is at most about the raw size plus a little; the raw chunk exactly raw_bytes.
    const std::uint64_t limit =
        (e.codec & (kCodecMeshoptVertex | kCodecMeshoptIndex)) ? 2ull * e.raw_bytes + 1024 : e.raw_bytes;
    auto plain = zstd_decompress(data, limit);
    if (!plain) return plain.error();
    data = std::move(*plain);
  }
  const bool quantized = e.codec & kCodecQuantized;
  const bool ambient = is_ambient(e.kind);
  const std::size_t element = ambient ? kAmbientBytes : kVertexBytes;
  const std::size_t stride = !quantized ? element : ambient ? kQuantizedAmbientBytes : kQuantizedVertexBytes;
  if (e.codec & kCodecMeshoptVertex) {
    if (std::uint64_t{e.count} * element != e.raw_bytes) return Error{"vertex count does not match its size"};
    std::vector<std::byte> plain(std::size_t{e.count} * stride);
    if (!meshopt_decode_vertices(data, e.count, stride, plain)) return Error{"corrupt vertex codec data"};
    data = std::move(plain);
  } else if (e.codec & kCodecMeshoptIndex) {
    if (std::uint64_t{e.count} * 4 != e.raw_bytes || e.count % 3 != 0)
      return Error{"index count does not match its size"};
    std::vector<std::byte> plain(e.raw_bytes);
    if (!meshopt_decode_indices(data, e.count, plain)) return Error{"corrupt index codec data"};
    data = std::move(plain);
  }
  if (quantized && ambient) {
    if (data.size() != std::size_t{e.count} * kQuantizedAmbientBytes)
      return Error{"quantized ambient does not match its count"};
    std::vector<std::byte> plain(std::size_t{e.count} * kAmbientBytes);
    Quantizer::decode_ambient(data, plain);
    data = std::move(plain);
  } else if (quantized) {
    if (data.size() != std::size_t{e.count} * kQuantizedVertexBytes || !context.quantizer)
      return Error{"quantized vertices do not match their count"};
    std::vector<std::byte> plain(std::size_t{e.count} * kVertexBytes);
    context.quantizer->decode_vertices(data, plain);
    data = std::move(plain);
  }
  if (e.codec & kCodecTexelPredict) {
    if (!context.texels) return Error{"texel prediction outside a texture"};
    if (data.size() != context.texels->bytes()) return Error{"predicted texels do not match the texture's size"};
    std::vector<std::byte> plain(data.size());
    texel_filter(data, *context.texels, plain, /*forward=*/false);
    data = std::move(plain);
  }
  if (data.size() != e.raw_bytes)
    return Error{"decodes to " + std::to_string(data.size()) + " bytes, " + std::to_string(e.raw_bytes) + " expected"};
  return data;
}

}  // namespace ictinus::streaming::detail
