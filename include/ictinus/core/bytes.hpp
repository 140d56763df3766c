// ictinus/core/bytes.hpp: plain values to and from bytes, for file formats laid
// out as little-endian records (the machines Ictinus targets are little-endian).
// The reader fails, never reads past the end: a corrupt size becomes an error
// the caller names. Runtime header: allocates only the writer's vector.
#pragma once

#include <cstddef>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace ictinus {

// Appends plain values to a byte vector.
struct ByteWriter {
  std::vector<std::byte> bytes;
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void put_all(std::span<const T> values) {
    const auto b = std::as_bytes(values);
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
};

// Reads plain values from bytes, failing (returning false) past the end.
struct ByteReader {
  std::span<const std::byte> bytes;
  std::size_t at = 0;
  template <class T>
    requires std::is_trivially_copyable_v<T>
  bool get(T& value) {
    if (bytes.size() - at < sizeof(T)) return false;
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  bool get_all(std::vector<T>& values, std::size_t count) {
    if (count > (bytes.size() - at) / sizeof(T)) return false;
    values.resize(count);
    if (count) std::memcpy(values.data(), bytes.data() + at, count * sizeof(T));  // data() may be null when empty
    at += count * sizeof(T);
    return true;
  }
  bool done() const { return at == bytes.size(); }
};

}  // namespace ictinus
