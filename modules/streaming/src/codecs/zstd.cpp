// streaming_bake: the zstd codec (kCodecZstd), the last stage of every chunk.
#include "codecs.hpp"

#include <zstd.h>

namespace ictinus::streaming::detail {

std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level) {
  std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  out.resize(ZSTD_isError(n) ? 0 : n);
  return out;
}

Result<std::vector<std::byte>> zstd_decompress(std::span<const std::byte> stored, std::uint64_t limit) {
  const unsigned long long size = ZSTD_getFrameContentSize(stored.data(), stored.size());
  if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > limit)
    return Error{"bad zstd frame"};
  std::vector<std::byte> plain(static_cast<std::size_t>(size));
  const std::size_t n = ZSTD_decompress(plain.data(), plain.size(), stored.data(), stored.size());
  if (ZSTD_isError(n) || n != plain.size())
    return Error{std::string("zstd: ") + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short frame")};
  return plain;
}

}  // namespace ictinus::streaming::detail
