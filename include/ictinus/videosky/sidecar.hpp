// ictinus/videosky/sidecar.hpp: the .isky sidecar beside a video sky, the
// per-frame SH, sun and flow the player needs: versioned, checksummed (CRC-32),
// bounds-checked on read (docs/file_formats.md). Runtime header (core and
// playback.hpp): the bake tier writes it, the GL player reads it.
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/videosky/playback.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace ictinus::videosky {

enum class Codec : std::uint32_t { kH264 = 0, kMpeg4 = 1 };

// The sidecar's contents.
struct Sidecar {
  std::uint32_t version = 1;
  int frame_count = 0;
  int size = 0;  // of the square paraboloid frames
  int flow_grid = 16;
  Codec codec = Codec::kH264;
  float fps = 30.0f;
  FlowAttenuation attenuation;
  std::string video_name;  // relative to the sidecar
  std::uint64_t video_bytes = 0;
  std::uint32_t video_crc = 0;
  std::vector<FrameParams> frames;
  std::vector<std::vector<vec2>> flow;  // frame_count - 1 fields, as decoded from half floats
};

namespace detail {

inline constexpr char kMagic[4] = {'I', 'S', 'K', 'Y'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::uint32_t kRecordFloats = 27 + 3 + 3 + 3 + 1;
inline constexpr std::size_t kHeaderBytes = 4 + 4 * 5 + 4 * 3 + 4 + 8 + 4 + 4;

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  std::vector<std::byte> bytes;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> b) : bytes_(b) {}
  template <typename T>
  bool get(T& v) {
    if (pos_ + sizeof(T) > bytes_.size()) return false;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_bytes(void* out, std::size_t n) {
    if (pos_ + n > bytes_.size()) return false;
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  std::size_t position() const { return pos_; }

 private:
  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
};

}  // namespace detail

inline const char* to_string(Codec codec) { return codec == Codec::kH264 ? "h264" : "mpeg4"; }

// CRC-32 (IEEE, zlib's) of bytes, continuing from `crc`.
inline std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::byte b : bytes) crc = table[(crc ^ std::uint32_t(b)) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

inline Result<void> write_sidecar(const std::filesystem::path& path, const Sidecar& s) {
  const std::size_t fields = std::size_t(std::max(s.frame_count - 1, 0));
  if (int(s.frames.size()) != s.frame_count || s.flow.size() != fields)
    return make_error(path.string(), "sidecar frame and flow counts disagree");
  detail::Writer w;
  w.bytes.insert(w.bytes.end(), reinterpret_cast<const std::byte*>(detail::kMagic),
                 reinterpret_cast<const std::byte*>(detail::kMagic) + 4);
  w.put(detail::kVersion);
  w.put(std::uint32_t(s.frame_count));
  w.put(std::uint32_t(s.size));
  w.put(std::uint32_t(s.flow_grid));
  w.put(std::uint32_t(s.codec));
  w.put(s.fps);
  w.put(s.attenuation.inner_deg);
  w.put(s.attenuation.outer_deg);
  w.put(std::uint32_t(s.video_name.size()));
  w.put(s.video_bytes);
  w.put(s.video_crc);
  w.put(detail::kRecordFloats);
  for (char c : s.video_name) w.put(c);
  for (const FrameParams& f : s.frames) {
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c) w.put(f.sh[i][c]);
    w.put(f.floor);
    w.put(f.log_lo);
    w.put(f.log_hi);
    for (int c = 0; c < 3; ++c) w.put(f.sun_direction[c]);
    for (int c = 0; c < 3; ++c) w.put(f.sun_irradiance[c]);
    w.put(f.sun_radius_deg);
  }
  for (const auto& field : s.flow) {
    if (int(field.size()) != s.flow_grid * s.flow_grid)
      return make_error(path.string(), "a flow field is not flow_grid x flow_grid");
    for (const vec2& f : field) w.put(pack_flow(f));
  }
  w.put(crc32(w.bytes));
  return write_file(path, std::string_view(reinterpret_cast<const char*>(w.bytes.data()), w.bytes.size()));
}

// Errors name the file and what is wrong: not a sidecar, version, truncated, sizes
// out of range, checksum mismatch.
inline Result<Sidecar> read_sidecar(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(name, "cannot open the sidecar");
  in.seekg(0, std::ios::end);
  std::vector<std::byte> bytes(std::size_t(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
  if (bytes.size() < detail::kHeaderBytes + 4) return make_error(name, "truncated: shorter than a sidecar header");
  if (std::memcmp(bytes.data(), detail::kMagic, 4) != 0)
    return make_error(name, "not a video-sky sidecar (no ISKY magic)");
  detail::Reader r(bytes);
  char magic[4];
  r.get_bytes(magic, 4);
  Sidecar s;
  std::uint32_t frame_count, size, grid, codec, name_length, record_floats;
  r.get(s.version);
  if (s.version != detail::kVersion)
    return make_error(name, "sidecar version " + std::to_string(s.version) + ", this reader knows version " +
                                std::to_string(detail::kVersion));
  r.get(frame_count);
  r.get(size);
  r.get(grid);
  r.get(codec);
  r.get(s.fps);
  r.get(s.attenuation.inner_deg);
  r.get(s.attenuation.outer_deg);
  r.get(name_length);
  r.get(s.video_bytes);
  r.get(s.video_crc);
  r.get(record_floats);
  if (frame_count < 1 || frame_count > 1000000) return make_error(name, "frame count out of range");
  if (size < 2 || size > 16384 || size % 2) return make_error(name, "frame size out of range");
  if (grid < 1 || grid > 1024) return make_error(name, "flow grid out of range");
  if (codec > 1) return make_error(name, "unknown codec " + std::to_string(codec));
  if (name_length < 1 || name_length > 4096) return make_error(name, "video name length out of range");
  if (record_floats != detail::kRecordFloats) return make_error(name, "unexpected frame record size");
  const std::uint64_t expected = detail::kHeaderBytes + std::uint64_t(name_length) +
                                 std::uint64_t(frame_count) * detail::kRecordFloats * 4 +
                                 std::uint64_t(frame_count - 1) * grid * grid * 4 + 4;
  if (bytes.size() != expected)
    return make_error(name, "truncated or padded: " + std::to_string(bytes.size()) + " bytes, the header says " +
                                std::to_string(expected));
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + bytes.size() - 4, 4);
  if (crc32(std::span(bytes).first(bytes.size() - 4)) != stored_crc)
    return make_error(name, "checksum mismatch: the sidecar is corrupt");
  s.frame_count = int(frame_count);
  s.size = int(size);
  s.flow_grid = int(grid);
  s.codec = Codec(codec);
  s.video_name.resize(name_length);
  r.get_bytes(s.video_name.data(), name_length);
  s.frames.resize(frame_count);
  for (FrameParams& f : s.frames) {
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c) r.get(f.sh[i][c]);
    r.get(f.floor);
    r.get(f.log_lo);
    r.get(f.log_hi);
    for (int c = 0; c < 3; ++c) r.get(f.sun_direction[c]);
    for (int c = 0; c < 3; ++c) r.get(f.sun_irradiance[c]);
    r.get(f.sun_radius_deg);
    if (!(f.log_hi > f.log_lo) || !(f.floor > 0.0f))
      return make_error(name, "a frame record has no valid log range or floor");
  }
  s.flow.resize(frame_count - 1);
  for (auto& field : s.flow) {
    field.resize(std::size_t(grid) * grid);
    for (vec2& f : field) {
      std::uint32_t bits = 0;
      r.get(bits);
      f = unpack_flow(bits);
    }
  }
  return s;
}

}  // namespace ictinus::videosky
