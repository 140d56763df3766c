// streaming_bake: meshoptimizer's vertex and index buffer codecs (kCodecMeshoptVertex,
// kCodecMeshoptIndex), tried before zstd and kept where the pair is smaller.
#include "codecs.hpp"

#include <meshoptimizer.h>

#include <algorithm>

namespace ictinus::streaming::detail {

std::vector<std::byte> meshopt_encode_vertices(std::span<const std::byte> raw, std::size_t count, std::size_t stride) {
  std::vector<std::byte> out(meshopt_encodeVertexBufferBound(count, stride));
  out.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(out.data()), out.size(), raw.data(), count,
                                        stride));
  return out;
}

std::vector<std::byte> meshopt_encode_indices(std::span<const std::uint32_t> indices) {
  std::uint32_t vertex_count = 0;
  for (std::uint32_t i : indices) vertex_count = std::max(vertex_count, i + 1);
  std::vector<std::byte> out(meshopt_encodeIndexBufferBound(indices.size(), vertex_count));
  out.resize(meshopt_encodeIndexBuffer(reinterpret_cast<unsigned char*>(out.data()), out.size(), indices.data(),
                                       indices.size()));
  return out;
}

bool meshopt_decode_vertices(std::span<const std::byte> encoded, std::size_t count, std::size_t stride,
                             std::span<std::byte> out) {
  return out.size() == count * stride &&
         meshopt_decodeVertexBuffer(out.data(), count, stride, reinterpret_cast<const unsigned char*>(encoded.data()),
                                    encoded.size()) == 0;
}

bool meshopt_decode_indices(std::span<const std::byte> encoded, std::size_t count, std::span<std::byte> out) {
  return out.size() == count * 4 &&
         meshopt_decodeIndexBuffer(out.data(), count, 4, reinterpret_cast<const unsigned char*>(encoded.data()),
                                   encoded.size()) == 0;
}

}  // namespace ictinus::streaming::detail
