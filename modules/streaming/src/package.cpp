// streaming: the chunked package writer and the reader that trusts nothing.
#include <ictinus/streaming/package.hpp>

#include <meshoptimizer.h>
#include <xxhash.h>
#include <zstd.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace ictinus::streaming {

using pb_geometry::PbVertex;

const char* to_string(ChunkKind kind) {
  switch (kind) {
    case ChunkKind::kMeta:
      return "meta";
    case ChunkKind::kIndices:
      return "indices";
    case ChunkKind::kFineVertices:
      return "fine vertices";
    case ChunkKind::kCoarseVertices:
      return "coarse vertices";
    case ChunkKind::kParents:
      return "parents";
    case ChunkKind::kCbh:
      return "coarse buffer hierarchy";
    case ChunkKind::kAmbient:
      return "ambient";
    case ChunkKind::kAmbientCoarse:
      return "coarse ambient";
  }
  return "unknown";
}

namespace {

constexpr char kMagic[4] = {'I', 'P', 'B', 'S'};

// Fuzzing builds accept any checksum, so the fuzzer reaches the decoders behind
// them (the convention libFuzzer and OSS-Fuzz use); never defined otherwise.
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
constexpr bool kVerifyChecksums = false;
#else
constexpr bool kVerifyChecksums = true;
#endif
bool hash_mismatch(const void* data, std::size_t size, std::uint64_t expected) {
  return kVerifyChecksums && XXH64(data, size, 0) != expected;
}
constexpr std::size_t kHeaderBytes = 48;
// No decoded chunk is larger than this; a TOC claiming more is corrupt.
constexpr std::uint32_t kMaxRawBytes = 1u << 30;

// Appends plain values to a byte vector.
struct Writer {
  std::vector<std::byte> bytes;
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <class T>
  void put_all(std::span<const T> values) {
    const auto b = std::as_bytes(values);
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
};

// Reads plain values from bytes, failing (not crashing) past the end.
struct Reader {
  std::span<const std::byte> bytes;
  std::size_t at = 0;
  template <class T>
  bool get(T& value) {
    if (bytes.size() - at < sizeof(T)) return false;
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  template <class T>
  bool get_all(std::vector<T>& values, std::size_t count) {
    if (count > (bytes.size() - at) / sizeof(T)) return false;
    values.resize(count);
    if (count) std::memcpy(values.data(), bytes.data() + at, count * sizeof(T));  // data() may be null when empty
    at += count * sizeof(T);
    return true;
  }
  bool done() const { return at == bytes.size(); }
};

// ---- quantized vertices (WriteOptions::quantize) ----------------------------

struct QuantizedVertex {
  std::uint64_t position;  // 3 x 21 bits on the mesh's grid
  std::uint32_t normal;    // octahedral, 2 x 16 bits
  std::uint32_t uv;        // 2 x 16 bits over the cluster's UV range
};
static_assert(sizeof(QuantizedVertex) == 16);

constexpr float kGrid = float((1u << 21) - 1);

// One quantizer per cluster: the mesh's position grid (shared by every cluster)
// and the cluster's UV grid (shared by all its LODs). Decoding is a fixed float
// expression of the stored integers, so equal inputs decode to equal floats.
struct Quantizer {
  vec3 origin{0.0f}, step{0.0f};
  vec2 uv_origin{0.0f}, uv_step{0.0f};

  Quantizer(const Aabb& bounds, vec2 uv_min, vec2 uv_max) {
    if (!bounds.empty()) {
      origin = bounds.min;
      step = bounds.extent() / kGrid;
    }
    uv_origin = uv_min;
    uv_step = (uv_max - uv_min) / 65535.0f;
  }

  static std::uint32_t level(float x, float origin, float step, float levels) {
    if (!(step > 0.0f)) return 0;
    return static_cast<std::uint32_t>(std::clamp(std::round((x - origin) / step), 0.0f, levels));
  }
  static std::uint32_t snorm16(float x) {
    return static_cast<std::uint32_t>(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f) + 32767);
  }
  static float from_snorm16(std::uint32_t q) { return (float(q) - 32767.0f) / 32767.0f; }

  QuantizedVertex encode(const pb_geometry::PbVertex& v) const {
    QuantizedVertex q{};
    for (int a = 0; a < 3; ++a)
      q.position |= std::uint64_t{level(v.position[a], origin[a], step[a], kGrid)} << (21 * a);
    // Octahedral normal (Meyer et al. 2010, "On floating-point normal vectors").
    vec3 n = v.normal / std::max(std::abs(v.normal.x) + std::abs(v.normal.y) + std::abs(v.normal.z), 1e-20f);
    vec2 o{n.x, n.y};
    if (n.z < 0.0f) o = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
    q.normal = snorm16(o.x) | (snorm16(o.y) << 16);
    q.uv = level(v.u, uv_origin.x, uv_step.x, 65535.0f) | (level(v.v, uv_origin.y, uv_step.y, 65535.0f) << 16);
    return q;
  }

  pb_geometry::PbVertex decode(const QuantizedVertex& q) const {
    pb_geometry::PbVertex v;
    for (int a = 0; a < 3; ++a) v.position[a] = origin[a] + float((q.position >> (21 * a)) & 0x1fffff) * step[a];
    const vec2 o{from_snorm16(q.normal & 0xffff), from_snorm16(q.normal >> 16)};
    vec3 n{o.x, o.y, 1.0f - std::abs(o.x) - std::abs(o.y)};
    if (n.z < 0.0f) {
      const vec2 folded = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
      n.x = folded.x;
      n.y = folded.y;
    }
    v.normal = glm::normalize(n);
    v.u = uv_origin.x + float(q.uv & 0xffff) * uv_step.x;
    v.v = uv_origin.y + float(q.uv >> 16) * uv_step.y;
    return v;
  }
};

std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level) {
  std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  out.resize(ZSTD_isError(n) ? 0 : n);
  return out;
}

// The smallest encoding of `raw` among zstd alone and (when given) a meshopt codec then zstd.
std::pair<std::vector<std::byte>, std::uint8_t> encode(std::span<const std::byte> raw, ChunkKind kind,
                                                       std::uint32_t count, const WriteOptions& options,
                                                       const Quantizer& quantizer) {
  const bool vertices = kind == ChunkKind::kFineVertices || kind == ChunkKind::kCoarseVertices;
  std::uint8_t base = 0;
  std::vector<std::byte> quantized;
  std::size_t stride = sizeof(PbVertex);
  if (vertices && options.quantize) {
    quantized.resize(std::size_t{count} * sizeof(QuantizedVertex));
    for (std::uint32_t i = 0; i < count; ++i) {
      PbVertex v;
      std::memcpy(&v, raw.data() + std::size_t{i} * sizeof(PbVertex), sizeof v);
      const QuantizedVertex q = quantizer.encode(v);
      std::memcpy(quantized.data() + std::size_t{i} * sizeof q, &q, sizeof q);
    }
    raw = quantized;
    stride = sizeof(QuantizedVertex);
    base = kCodecQuantized;
  }
  std::vector<std::byte> best = zstd_compress(raw, options.zstd_level);
  std::uint8_t codec = std::uint8_t(base | kCodecZstd);
  if (!options.meshopt_codecs || count == 0) return {best, codec};
  std::vector<std::byte> pre;
  std::uint8_t pre_codec = 0;
  if (vertices) {
    pre.resize(meshopt_encodeVertexBufferBound(count, stride));
    pre.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(pre.data()), pre.size(), raw.data(), count,
                                          stride));
    pre_codec = kCodecMeshoptVertex;
  } else if (kind == ChunkKind::kIndices && count % 3 == 0) {
    const auto* indices = reinterpret_cast<const unsigned int*>(raw.data());
    std::uint32_t vertex_count = 0;
    for (std::uint32_t i = 0; i < count; ++i) vertex_count = std::max(vertex_count, indices[i] + 1);
    pre.resize(meshopt_encodeIndexBufferBound(count, vertex_count));
    pre.resize(meshopt_encodeIndexBuffer(reinterpret_cast<unsigned char*>(pre.data()), pre.size(), indices, count));
    pre_codec = kCodecMeshoptIndex;
  }
  if (pre.empty()) return {best, codec};
  std::vector<std::byte> both = zstd_compress(pre, options.zstd_level);
  if (!both.empty() && both.size() < best.size()) return {both, std::uint8_t(base | kCodecZstd | pre_codec)};
  return {best, codec};
}

std::pair<vec2, vec2> uv_range(const pb_geometry::Cluster& c) {
  vec2 lo{std::numeric_limits<float>::max()}, hi{std::numeric_limits<float>::lowest()};
  for (const pb_geometry::ClusterLod& lod : c.lods)
    for (const auto* buffer : {&lod.fine, &lod.coarse})
      for (const PbVertex& v : *buffer) {
        lo = glm::min(lo, vec2(v.u, v.v));
        hi = glm::max(hi, vec2(v.u, v.v));
      }
  if (lo.x > hi.x) return {vec2(0.0f), vec2(0.0f)};
  return {lo, hi};
}

std::vector<std::byte> meta_chunk(const pb_geometry::ProgressiveMesh& mesh) {
  Writer w;
  w.put(std::uint32_t(mesh.lod_count));
  w.put(std::uint32_t(mesh.clusters.size()));
  w.put(std::uint32_t(mesh.has_uvs ? 1 : 0));
  w.put(mesh.max_cluster_radius);
  w.put(mesh.bounds.min);
  w.put(mesh.bounds.max);
  for (const pb_geometry::Cluster& c : mesh.clusters) {
    w.put(c.bounds.center);
    w.put(c.bounds.radius);
    const auto [uv_min, uv_max] = uv_range(c);
    w.put(uv_min);
    w.put(uv_max);
    for (const pb_geometry::ClusterLod& lod : c.lods) {
      w.put(std::uint32_t(lod.fine.size()));
      w.put(std::uint32_t(lod.indices.size()));
      w.put(lod.acmr);
      w.put(lod.atvr);
    }
  }
  return std::move(w.bytes);
}

std::vector<std::byte> cbh_chunk(const cbh::CoarseBuffer& coarse) {
  Writer w;
  w.put(std::uint32_t(coarse.tree.nodes.size()));
  w.put(coarse.tree.root);
  for (const cbh::Node& n : coarse.tree.nodes) {
    w.put(n.bounds.center);
    w.put(n.bounds.radius);
    w.put(n.left);
    w.put(n.right);
    w.put(n.first_cluster);
    w.put(n.cluster_count);
    w.put(n.first_index);
    w.put(n.index_count);
  }
  w.put_all(std::span<const std::uint32_t>(coarse.tree.cluster_order));
  w.put(std::uint32_t(coarse.vertices.size()));
  w.put_all(std::span<const PbVertex>(coarse.vertices));
  w.put(std::uint32_t(coarse.indices.size()));
  w.put_all(std::span<const std::uint32_t>(coarse.indices));
  w.put(std::uint32_t(coarse.ambient.size()));
  w.put_all(std::span<const vec4>(coarse.ambient));
  return std::move(w.bytes);
}

bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

Result<WriteReport> write_package(const std::filesystem::path& path, const pb_geometry::ProgressiveMesh& mesh,
                                  const cbh::CoarseBuffer& coarse, const WriteOptions& options,
                                  const Reporter& reporter) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return make_error(path.string(), "cannot be written");
  WriteReport report;
  std::vector<ChunkEntry> toc;
  std::uint64_t offset = kHeaderBytes;
  out.write(std::string(kHeaderBytes, '\0').data(), kHeaderBytes);  // patched at the end

  auto add = [&](std::span<const std::byte> raw, std::uint32_t cluster, int lod, ChunkKind kind,
                 std::uint32_t count) -> Result<void> {
    if (raw.size() > kMaxRawBytes)
      return make_error(path.string(), std::string(to_string(kind)) + " of cluster " + std::to_string(cluster) +
                                           " is over 1 GiB: split the mesh into smaller clusters");
    const Quantizer quantizer = cluster == kNoCluster ? Quantizer(mesh.bounds, vec2(0.0f), vec2(0.0f))
                                                      : Quantizer(mesh.bounds, uv_range(mesh.clusters[cluster]).first,
                                                                  uv_range(mesh.clusters[cluster]).second);
    auto [stored, codec] = encode(raw, kind, count, options, quantizer);
    ChunkEntry e;
    e.cluster = cluster;
    e.lod = static_cast<std::uint16_t>(lod);
    e.kind = kind;
    e.codec = codec;
    e.offset = offset;
    e.stored_bytes = static_cast<std::uint32_t>(stored.size());
    e.raw_bytes = static_cast<std::uint32_t>(raw.size());
    e.count = count;
    e.hash = XXH64(stored.data(), stored.size(), 0);
    out.write(reinterpret_cast<const char*>(stored.data()), static_cast<std::streamsize>(stored.size()));
    offset += stored.size();
    report.raw_bytes += raw.size();
    report.bytes_per_kind[static_cast<int>(kind)] += stored.size();
    toc.push_back(e);
    return {};
  };

  if (auto r = add(meta_chunk(mesh), kNoCluster, 0, ChunkKind::kMeta, 0); !r) return r.error();
  if (auto r = add(cbh_chunk(coarse), kNoCluster, 0, ChunkKind::kCbh, 0); !r) return r.error();
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    const auto id = static_cast<std::uint32_t>(c);
    for (int lod = 0; lod < mesh.lod_count; ++lod) {
      const pb_geometry::ClusterLod& l = mesh.clusters[c].lods[static_cast<std::size_t>(lod)];
      const auto vertices = static_cast<std::uint32_t>(l.fine.size());
      for (auto r : {add(std::as_bytes(std::span(l.indices)), id, lod, ChunkKind::kIndices,
                         static_cast<std::uint32_t>(l.indices.size())),
                     add(std::as_bytes(std::span(l.fine)), id, lod, ChunkKind::kFineVertices, vertices),
                     add(std::as_bytes(std::span(l.coarse)), id, lod, ChunkKind::kCoarseVertices, vertices),
                     add(std::as_bytes(std::span(l.parent)), id, lod, ChunkKind::kParents, vertices)})
        if (!r) return r.error();
      if (!l.ambient.empty()) {
        for (auto r : {add(std::as_bytes(std::span(l.ambient)), id, lod, ChunkKind::kAmbient, vertices),
                       add(std::as_bytes(std::span(l.ambient_coarse)), id, lod, ChunkKind::kAmbientCoarse, vertices)})
          if (!r) return r.error();
      }
    }
    reporter.report("packing", float(c + 1) / float(mesh.clusters.size()));
  }

  const std::uint64_t toc_offset = offset;
  out.write(reinterpret_cast<const char*>(toc.data()), static_cast<std::streamsize>(toc.size() * sizeof(ChunkEntry)));
  const std::uint64_t file_bytes = toc_offset + toc.size() * sizeof(ChunkEntry);
  Writer h;
  h.put(kMagic);
  h.put(kPackageVersion);
  h.put(std::uint32_t(toc.size()));
  h.put(std::uint32_t(0));
  h.put(toc_offset);
  h.put(file_bytes);
  h.put(std::uint64_t(XXH64(toc.data(), toc.size() * sizeof(ChunkEntry), 0)));
  h.put(std::uint64_t(XXH64(h.bytes.data(), h.bytes.size(), 0)));
  out.seekp(0);
  out.write(reinterpret_cast<const char*>(h.bytes.data()), static_cast<std::streamsize>(h.bytes.size()));
  out.close();
  if (!out) return make_error(path.string(), "write failed (disk full?)");
  report.file_bytes = file_bytes;
  report.chunks = toc.size();
  return report;
}

// ---- reader -------------------------------------------------------------------

Package::Package(Package&& o) noexcept { *this = std::move(o); }
Package& Package::operator=(Package&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    file_bytes_ = o.file_bytes_;
    info_ = std::move(o.info_);
    entries_ = std::move(o.entries_);
    lookup_ = std::move(o.lookup_);
    cbh_entry_ = o.cbh_entry_;
  }
  return *this;
}
Package::~Package() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Package::describe(const ChunkEntry& e) const {
  const auto index = static_cast<std::size_t>(&e - entries_.data());
  std::string s = "chunk " + std::to_string(index) + " (";
  if (e.cluster == kNoCluster) return s + to_string(e.kind) + ")";
  return s + "cluster " + std::to_string(e.cluster) + ", LOD " + std::to_string(e.lod) + ", " + to_string(e.kind) + ")";
}

const ChunkEntry* Package::find(std::uint32_t cluster, int lod, ChunkKind kind) const {
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count) return nullptr;
  const std::size_t slot =
      (std::size_t{cluster} * std::size_t(info_.lod_count) + std::size_t(lod)) * kChunkKinds + std::size_t(kind);
  const std::int32_t i = lookup_[slot];
  return i < 0 ? nullptr : &entries_[static_cast<std::size_t>(i)];
}

Result<void> Package::read_stored(const ChunkEntry& e, std::vector<std::byte>& out) const {
  out.resize(e.stored_bytes);
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(e.offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      return make_error(path_.string(), describe(e) + ": " + (n < 0 ? std::strerror(errno) : "file ends early"));
    done += static_cast<std::size_t>(n);
  }
  if (hash_mismatch(out.data(), out.size(), e.hash))
    return make_error(path_.string(), describe(e) + ": checksum mismatch");
  return {};
}

Result<std::vector<std::byte>> Package::read_raw(const ChunkEntry& e) const {
  std::vector<std::byte> stored;
  if (auto r = read_stored(e, stored); !r) return r.error();
  const std::string where = describe(e);
  std::vector<std::byte> data = std::move(stored);
  if (e.codec & kCodecZstd) {
    const unsigned long long size = ZSTD_getFrameContentSize(data.data(), data.size());
    // The meshopt codecs' output is at most about the raw size plus a little; the raw chunk exactly raw_bytes.
    const unsigned long long limit =
        (e.codec & (kCodecMeshoptVertex | kCodecMeshoptIndex)) ? 2ull * e.raw_bytes + 1024 : e.raw_bytes;
    if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > limit)
      return make_error(path_.string(), where + ": bad zstd frame");
    std::vector<std::byte> plain(static_cast<std::size_t>(size));
    const std::size_t n = ZSTD_decompress(plain.data(), plain.size(), data.data(), data.size());
    if (ZSTD_isError(n) || n != plain.size())
      return make_error(path_.string(), where + ": zstd: " + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short frame"));
    data = std::move(plain);
  }
  const bool quantized = e.codec & kCodecQuantized;
  const std::size_t stride = quantized ? sizeof(QuantizedVertex) : sizeof(PbVertex);
  if (e.codec & kCodecMeshoptVertex) {
    if (std::uint64_t{e.count} * sizeof(PbVertex) != e.raw_bytes)
      return make_error(path_.string(), where + ": vertex count does not match its size");
    std::vector<std::byte> plain(std::size_t{e.count} * stride);
    if (meshopt_decodeVertexBuffer(plain.data(), e.count, stride, reinterpret_cast<const unsigned char*>(data.data()),
                                   data.size()) != 0)
      return make_error(path_.string(), where + ": corrupt vertex codec data");
    data = std::move(plain);
  } else if (e.codec & kCodecMeshoptIndex) {
    if (std::uint64_t{e.count} * 4 != e.raw_bytes || e.count % 3 != 0)
      return make_error(path_.string(), where + ": index count does not match its size");
    std::vector<std::byte> plain(e.raw_bytes);
    if (meshopt_decodeIndexBuffer(plain.data(), e.count, 4, reinterpret_cast<const unsigned char*>(data.data()),
                                  data.size()) != 0)
      return make_error(path_.string(), where + ": corrupt index codec data");
    data = std::move(plain);
  }
  if (quantized) {
    if (data.size() != std::size_t{e.count} * sizeof(QuantizedVertex) || e.cluster >= info_.clusters.size())
      return make_error(path_.string(), where + ": quantized vertices do not match their count");
    const ClusterInfo& c = info_.clusters[e.cluster];
    const Quantizer quantizer(info_.bounds, c.uv_min, c.uv_max);
    std::vector<std::byte> plain(std::size_t{e.count} * sizeof(PbVertex));
    for (std::uint32_t i = 0; i < e.count; ++i) {
      QuantizedVertex q;
      std::memcpy(&q, data.data() + std::size_t{i} * sizeof q, sizeof q);
      const PbVertex v = quantizer.decode(q);
      std::memcpy(plain.data() + std::size_t{i} * sizeof v, &v, sizeof v);
    }
    data = std::move(plain);
  }
  if (data.size() != e.raw_bytes)
    return make_error(path_.string(), where + ": decodes to " + std::to_string(data.size()) + " bytes, " +
                                          std::to_string(e.raw_bytes) + " expected");
  return data;
}

Result<Package> Package::open(const std::filesystem::path& path) {
  Package p;
  p.path_ = path;
  const std::string name = path.string();
  p.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (p.fd_ < 0) return make_error(name, std::strerror(errno));
  struct stat st {};
  if (::fstat(p.fd_, &st) != 0 || !S_ISREG(st.st_mode)) return make_error(name, "not a regular file");
  const auto size = static_cast<std::uint64_t>(st.st_size);

  std::byte header[kHeaderBytes];
  if (size < kHeaderBytes || ::pread(p.fd_, header, kHeaderBytes, 0) != static_cast<ssize_t>(kHeaderBytes))
    return make_error(name, "too short for a package header (" + std::to_string(size) + " bytes)");
  Reader h{header};
  char magic[4];
  std::uint32_t version = 0, chunk_count = 0, reserved = 0;
  std::uint64_t toc_offset = 0, file_bytes = 0, toc_hash = 0, header_hash = 0;
  h.get(magic), h.get(version), h.get(chunk_count), h.get(reserved);
  h.get(toc_offset), h.get(file_bytes), h.get(toc_hash), h.get(header_hash);
  if (std::memcmp(magic, kMagic, 4) != 0) {
    if (std::memcmp(magic, "IPB0", 4) == 0)
      return make_error(name, "an unchunked package from an older ictinus-pack: pack the mesh again");
    return make_error(name, "not an Ictinus package (bad magic)");
  }
  if (version != kPackageVersion)
    return make_error(name, "package version " + std::to_string(version) + ", this reader reads version " +
                                std::to_string(kPackageVersion));
  if (hash_mismatch(header, 40, header_hash)) return make_error(name, "header checksum mismatch");
  if (file_bytes != size)
    return make_error(name, "truncated or extended: the header says " + std::to_string(file_bytes) +
                                " bytes, the file has " + std::to_string(size));
  if (chunk_count < 2 || toc_offset < kHeaderBytes || toc_offset > size ||
      (size - toc_offset) != std::uint64_t{chunk_count} * sizeof(ChunkEntry))
    return make_error(name, "table of contents does not fit the file");
  p.file_bytes_ = size;
  p.entries_.resize(chunk_count);
  if (::pread(p.fd_, p.entries_.data(), chunk_count * sizeof(ChunkEntry), static_cast<off_t>(toc_offset)) !=
      static_cast<ssize_t>(chunk_count * sizeof(ChunkEntry)))
    return make_error(name, "cannot read the table of contents");
  if (hash_mismatch(p.entries_.data(), chunk_count * sizeof(ChunkEntry), toc_hash))
    return make_error(name, "table of contents checksum mismatch");
  for (const ChunkEntry& e : p.entries_) {
    if (e.offset < kHeaderBytes || e.offset > toc_offset || e.stored_bytes > toc_offset - e.offset ||
        e.raw_bytes > kMaxRawBytes || static_cast<int>(e.kind) >= kChunkKinds || (e.codec & ~15u) != 0 ||
        ((e.codec & kCodecQuantized) && e.kind != ChunkKind::kFineVertices && e.kind != ChunkKind::kCoarseVertices))
      return make_error(name, p.describe(e) + ": entry out of range");
  }

  // The meta chunk: lod count, bounds, clusters.
  const ChunkEntry& meta_entry = p.entries_[0];
  if (meta_entry.kind != ChunkKind::kMeta) return make_error(name, "chunk 0 is not the meta chunk");
  auto meta = p.read_raw(meta_entry);
  if (!meta) return meta.error();
  Reader m{*meta};
  std::uint32_t lod_count = 0, cluster_count = 0, flags = 0;
  PackageInfo& info = p.info_;
  if (!m.get(lod_count) || !m.get(cluster_count) || !m.get(flags) || !m.get(info.max_cluster_radius) ||
      !m.get(info.bounds.min) || !m.get(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": too short");
  if (!finite(info.bounds.min) || !finite(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": non-finite bounds");
  if (lod_count < 1 || lod_count > 16) return make_error(name, p.describe(meta_entry) + ": bad LOD count");
  const std::size_t per_cluster = 32 + std::size_t{lod_count} * 16;
  if (cluster_count > (meta->size() - m.at) / per_cluster)
    return make_error(name, p.describe(meta_entry) + ": " + std::to_string(cluster_count) + " clusters do not fit");
  info.lod_count = static_cast<int>(lod_count);
  info.has_uvs = flags & 1;
  info.clusters.resize(cluster_count);
  for (std::uint32_t c = 0; c < cluster_count; ++c) {
    ClusterInfo& ci = info.clusters[c];
    m.get(ci.bounds.center), m.get(ci.bounds.radius), m.get(ci.uv_min), m.get(ci.uv_max);
    if (!finite(ci.bounds.center) || !std::isfinite(ci.bounds.radius) || ci.bounds.radius < 0.0f ||
        !std::isfinite(ci.uv_min.x + ci.uv_min.y + ci.uv_max.x + ci.uv_max.y))
      return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has bad bounds");
    ci.lods.resize(lod_count);
    for (LodInfo& l : ci.lods) m.get(l.vertices), m.get(l.indices), m.get(l.acmr), m.get(l.atvr);
  }
  if (!m.done()) return make_error(name, p.describe(meta_entry) + ": trailing bytes");

  // Every (cluster, LOD, kind) exactly once, its count as the meta chunk says.
  p.lookup_.assign(std::size_t{cluster_count} * lod_count * kChunkKinds, -1);
  for (std::size_t i = 1; i < p.entries_.size(); ++i) {
    const ChunkEntry& e = p.entries_[i];
    if (e.kind == ChunkKind::kCbh && e.cluster == kNoCluster && p.cbh_entry_ < 0) {
      p.cbh_entry_ = static_cast<std::int32_t>(i);
      continue;
    }
    if (e.kind == ChunkKind::kMeta || e.kind == ChunkKind::kCbh || e.cluster >= cluster_count || e.lod >= lod_count)
      return make_error(name, p.describe(e) + ": unexpected chunk");
    const LodInfo& l = info.clusters[e.cluster].lods[e.lod];
    const std::uint32_t want = e.kind == ChunkKind::kIndices ? l.indices : l.vertices;
    const bool ambient = e.kind == ChunkKind::kAmbient || e.kind == ChunkKind::kAmbientCoarse;
    const std::uint64_t element = e.kind == ChunkKind::kFineVertices || e.kind == ChunkKind::kCoarseVertices ? 32
                                  : ambient                                                                  ? 16
                                                                                                             : 4;
    info.has_ambient = info.has_ambient || ambient;
    if (e.count != want || std::uint64_t{e.count} * element != e.raw_bytes)
      return make_error(name, p.describe(e) + ": size does not match the meta chunk");
    std::int32_t& slot =
        p.lookup_[(std::size_t{e.cluster} * lod_count + e.lod) * kChunkKinds + static_cast<std::size_t>(e.kind)];
    if (slot >= 0) return make_error(name, p.describe(e) + ": duplicate chunk");
    slot = static_cast<std::int32_t>(i);
  }
  if (p.cbh_entry_ < 0) return make_error(name, "no coarse buffer hierarchy chunk");
  for (std::uint32_t c = 0; c < cluster_count; ++c)
    for (std::uint32_t lod = 0; lod < lod_count; ++lod)
      for (ChunkKind kind :
           {ChunkKind::kIndices, ChunkKind::kFineVertices, ChunkKind::kCoarseVertices, ChunkKind::kParents})
        if (!p.find(c, static_cast<int>(lod), kind))
          return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                      to_string(kind) + " chunk");
  if (info.has_ambient)
    for (std::uint32_t c = 0; c < cluster_count; ++c)
      for (std::uint32_t lod = 0; lod < lod_count; ++lod)
        for (ChunkKind kind : {ChunkKind::kAmbient, ChunkKind::kAmbientCoarse})
          if (!p.find(c, static_cast<int>(lod), kind))
            return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                        to_string(kind) + " chunk (other cluster LODs have one)");
  return p;
}

Result<LodBuffers> Package::read_lod(std::uint32_t cluster, int lod) const {
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count)
    return make_error(path_.string(), "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
  LodBuffers out;
  auto read_into = [&](ChunkKind kind, auto& vec) -> Result<void> {
    const ChunkEntry* e = find(cluster, lod, kind);
    auto raw = read_raw(*e);
    if (!raw) return raw.error();
    vec.resize(raw->size() / sizeof(vec[0]));
    if (!raw->empty()) std::memcpy(vec.data(), raw->data(), raw->size());
    return {};
  };
  if (auto r = read_into(ChunkKind::kIndices, out.indices); !r) return r.error();
  if (auto r = read_into(ChunkKind::kFineVertices, out.fine); !r) return r.error();
  if (auto r = read_into(ChunkKind::kCoarseVertices, out.coarse); !r) return r.error();
  if (auto r = read_into(ChunkKind::kParents, out.parent); !r) return r.error();
  if (info_.has_ambient) {
    if (auto r = read_into(ChunkKind::kAmbient, out.ambient); !r) return r.error();
    if (auto r = read_into(ChunkKind::kAmbientCoarse, out.ambient_coarse); !r) return r.error();
  }
  const auto vertices = static_cast<std::uint32_t>(out.fine.size());
  for (std::uint32_t i : out.indices)
    if (i >= vertices)
      return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kIndices)) + ": index out of range");
  const std::uint32_t parent_vertices = info_.clusters[cluster].lods[std::min(lod + 1, info_.lod_count - 1)].vertices;
  for (std::uint32_t i : out.parent)
    if (i >= parent_vertices)
      return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kParents)) + ": parent out of range");
  return out;
}

Result<cbh::CoarseBuffer> Package::read_cbh() const {
  const ChunkEntry& e = entries_[static_cast<std::size_t>(cbh_entry_)];
  auto raw = read_raw(e);
  if (!raw) return raw.error();
  const std::string where = path_.string();
  auto bad = [&](const std::string& what) { return make_error(where, describe(e) + ": " + what); };
  Reader r{*raw};
  cbh::CoarseBuffer out;
  out.lod_count = info_.lod_count;
  std::uint32_t node_count = 0;
  if (!r.get(node_count) || !r.get(out.tree.root)) return bad("too short");
  const std::size_t n = info_.clusters.size();
  if (node_count != (n == 0 ? 0 : 2 * n - 1) || out.tree.root != std::int32_t(node_count) - 1)
    return bad("tree does not match the cluster count");
  out.tree.nodes.resize(node_count);
  for (cbh::Node& node : out.tree.nodes)
    if (!r.get(node.bounds.center) || !r.get(node.bounds.radius) || !r.get(node.left) || !r.get(node.right) ||
        !r.get(node.first_cluster) || !r.get(node.cluster_count) || !r.get(node.first_index) ||
        !r.get(node.index_count))
      return bad("too short");
  std::uint32_t vertex_count = 0, index_count = 0, ambient_count = 0;
  if (!r.get_all(out.tree.cluster_order, n) || !r.get(vertex_count) || !r.get_all(out.vertices, vertex_count) ||
      !r.get(index_count) || !r.get_all(out.indices, index_count) || !r.get(ambient_count) ||
      (ambient_count != 0 && ambient_count != vertex_count) || !r.get_all(out.ambient, ambient_count) || !r.done())
    return bad("sizes do not add up");
  // Structure: children before parents, ranges inside the buffers, indices inside the vertices.
  for (std::size_t i = 0; i < node_count; ++i) {
    const cbh::Node& node = out.tree.nodes[i];
    const bool leaf = i < n;
    if (leaf != (node.left < 0) ||
        (!leaf && (node.left >= std::int32_t(i) || node.right >= std::int32_t(i) || node.right < 0 || node.left < 0)) ||
        node.first_cluster > n || node.cluster_count > n - node.first_cluster || node.first_index > index_count ||
        node.index_count > index_count - node.first_index)
      return bad("node " + std::to_string(i) + " out of range");
  }
  out.cluster_first_index.resize(n);
  out.cluster_index_count.resize(n);
  for (std::uint32_t c = 0; c < n; ++c) {
    const std::uint32_t slot = out.tree.nodes[c].first_cluster;
    if (slot >= n || out.tree.cluster_order[slot] != c) return bad("leaf order is not a permutation");
    out.cluster_first_index[c] = out.tree.nodes[c].first_index;
    out.cluster_index_count[c] = out.tree.nodes[c].index_count;
  }
  for (std::uint32_t i : out.indices)
    if (i >= vertex_count) return bad("index out of range");
  return out;
}

Result<pb_geometry::ProgressiveMesh> Package::read_all() const {
  pb_geometry::ProgressiveMesh mesh;
  mesh.lod_count = info_.lod_count;
  mesh.has_uvs = info_.has_uvs;
  mesh.max_cluster_radius = info_.max_cluster_radius;
  mesh.bounds = info_.bounds;
  mesh.clusters.resize(info_.clusters.size());
  for (std::uint32_t c = 0; c < mesh.clusters.size(); ++c) {
    mesh.clusters[c].bounds = info_.clusters[c].bounds;
    for (int lod = 0; lod < info_.lod_count; ++lod) {
      auto buffers = read_lod(c, lod);
      if (!buffers) return buffers.error();
      pb_geometry::ClusterLod l;
      l.fine = std::move(buffers->fine);
      l.coarse = std::move(buffers->coarse);
      l.indices = std::move(buffers->indices);
      l.parent = std::move(buffers->parent);
      l.ambient = std::move(buffers->ambient);
      l.ambient_coarse = std::move(buffers->ambient_coarse);
      l.acmr = info_.clusters[c].lods[static_cast<std::size_t>(lod)].acmr;
      l.atvr = info_.clusters[c].lods[static_cast<std::size_t>(lod)].atvr;
      mesh.clusters[c].lods.push_back(std::move(l));
    }
  }
  return mesh;
}

}  // namespace ictinus::streaming
