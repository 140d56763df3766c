// ictinus/streaming/package.hpp: the chunked, out-of-core progressive-buffer
// package (.ipb) and its reader (compiled into ictinus::streaming).
//
// A package is a header, the chunks, and a table of contents at the end. Each
// chunk is one (cluster, LOD, kind) buffer, compressed on its own so a loader
// reads exactly what it wants: meshoptimizer's vertex or index codec first where
// it pays, then zstd; each checksummed with XXH64. Layout (little-endian):
//
//   header (48 B)  "IPBS", u32 version (1), u32 chunk_count, u32 reserved,
//                  u64 toc_offset, u64 file_bytes, u64 XXH64(toc), u64 XXH64(header's first 40 bytes)
//   chunks         stored bytes, back to back
//   toc            chunk_count x ChunkEntry (40 B each)
//
// Chunk 0 is the meta chunk (lod count, bounds, every cluster's sphere and per-LOD
// counts); the kCbh chunk is the coarse buffer hierarchy, always resident. The
// reader trusts nothing it reads: sizes against the file, offsets against the
// chunk area, counts against the meta chunk, every checksum, every decoded size;
// errors name the file and the chunk ("a.ipb: chunk 17 (cluster 3, LOD 1,
// fine vertices): checksum mismatch").
#pragma once

#include <ictinus/cbh/build.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace ictinus::streaming {

inline constexpr std::uint32_t kPackageVersion = 1;

enum class ChunkKind : std::uint8_t {
  kMeta = 0,            // cluster table
  kIndices = 1,         // u32 triangle list into the LOD's fine vertices
  kFineVertices = 2,    // PbVertex
  kCoarseVertices = 3,  // PbVertex, aligned with the fine ones (their parents)
  kParents = 4,         // u32 per fine vertex: its parent in LOD + 1's fine vertices
  kCbh = 5,             // the coarse buffer hierarchy (tree + coarse vertices + indices)
  kAmbient = 6,         // optional, for every cluster LOD or none: vec4 (bent normal, AO) per fine vertex
  kAmbientCoarse = 7,   // ... and its parent's, aligned with the fine vertices
};
inline constexpr int kChunkKinds = 8;
const char* to_string(ChunkKind kind);

// Bit flags: how a chunk's stored bytes decode (applied in reverse order).
inline constexpr std::uint8_t kCodecZstd = 1;
inline constexpr std::uint8_t kCodecMeshoptVertex = 2;
inline constexpr std::uint8_t kCodecMeshoptIndex = 4;
inline constexpr std::uint8_t kCodecQuantized = 8;  // vertices stored as 16 bytes (see WriteOptions::quantize)

inline constexpr std::uint32_t kNoCluster = 0xffffffffu;  // cluster of the meta and CBH chunks

struct ChunkEntry {  // 40 bytes on disk
  std::uint32_t cluster = kNoCluster;
  std::uint16_t lod = 0;
  ChunkKind kind = ChunkKind::kMeta;
  std::uint8_t codec = 0;
  std::uint64_t offset = 0;        // from the start of the file
  std::uint32_t stored_bytes = 0;  // on disk
  std::uint32_t raw_bytes = 0;     // decoded
  std::uint32_t count = 0;         // elements (vertices, indices, parents); 0 for meta and CBH
  std::uint32_t reserved = 0;
  std::uint64_t hash = 0;  // XXH64 of the stored bytes, seed 0
};
static_assert(sizeof(ChunkEntry) == 40);

// What the meta chunk says about one cluster LOD: enough to budget it unread.
struct LodInfo {
  std::uint32_t vertices = 0;
  std::uint32_t indices = 0;
  float acmr = 0.0f;
  float atvr = 0.0f;
};

struct ClusterInfo {
  Sphere bounds;
  vec2 uv_min{0.0f}, uv_max{0.0f};  // over all its LODs: the grid of its quantized UVs
  std::vector<LodInfo> lods;
};

struct PackageInfo {
  int lod_count = 0;
  bool has_uvs = false;
  bool has_ambient = false;  // kAmbient / kAmbientCoarse chunks for every cluster LOD
  float max_cluster_radius = 0.0f;
  Aabb bounds;
  std::vector<ClusterInfo> clusters;
};

struct WriteOptions {
  int zstd_level = 9;          // 1 (fast) .. 19 (small)
  bool meshopt_codecs = true;  // try meshoptimizer's codecs before zstd (kept where smaller)
  // Vertices as 16 bytes instead of 32: positions on a 21-bit grid over the whole
  // mesh's bounds, normals octahedral in 2 x 16 bits, UVs in 16 bits over each
  // cluster's UV range. Lossy (about 5e-7 of the extent), but the same input vertex
  // always decodes to the same floats: a vertex shared by two clusters (no crack),
  // or by a coarse buffer and its parent in the next LOD (no pop), stays identical.
  bool quantize = true;
};

struct WriteReport {
  std::uint64_t file_bytes = 0;
  std::uint64_t raw_bytes = 0;  // everything decoded
  std::uint64_t bytes_per_kind[kChunkKinds] = {};
  std::uint64_t chunks = 0;
};

// Writes `mesh` and its coarse buffer hierarchy `coarse` to `path` (overwrites).
// Errors: the file cannot be written; a buffer over 4 GiB.
Result<WriteReport> write_package(const std::filesystem::path& path, const pb_geometry::ProgressiveMesh& mesh,
                                  const cbh::CoarseBuffer& coarse, const WriteOptions& options = {},
                                  const Reporter& reporter = {});

// One cluster LOD's buffers as read from a package.
struct LodBuffers {
  std::vector<pb_geometry::PbVertex> fine;
  std::vector<pb_geometry::PbVertex> coarse;
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> parent;
  std::vector<vec4> ambient, ambient_coarse;  // empty without PackageInfo::has_ambient
};

// An open package. Reads are thread-safe (positioned reads on one descriptor).
class Package {
 public:
  // Reads and checks the header, the table of contents and the meta chunk.
  static Result<Package> open(const std::filesystem::path& path);

  Package(Package&& other) noexcept;
  Package& operator=(Package&& other) noexcept;
  Package(const Package&) = delete;
  Package& operator=(const Package&) = delete;
  ~Package();

  const PackageInfo& info() const { return info_; }
  std::span<const ChunkEntry> chunks() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t file_bytes() const { return file_bytes_; }

  // The chunk of (cluster, lod, kind), or null. O(1).
  const ChunkEntry* find(std::uint32_t cluster, int lod, ChunkKind kind) const;
  // "chunk 17 (cluster 3, LOD 1, fine vertices)": for messages.
  std::string describe(const ChunkEntry& entry) const;

  // Reads, verifies and decodes one chunk into raw bytes.
  Result<std::vector<std::byte>> read_raw(const ChunkEntry& entry) const;
  // The buffers of one cluster LOD, checked against the meta chunk (indices in
  // range, parents in range of LOD + 1).
  Result<LodBuffers> read_lod(std::uint32_t cluster, int lod) const;
  Result<cbh::CoarseBuffer> read_cbh() const;
  // Everything, as one in-memory progressive mesh.
  Result<pb_geometry::ProgressiveMesh> read_all() const;

  // Bytes one cluster LOD takes decoded (fine + coarse + indices + parents, and the
  // ambient stream with `ambient`).
  static std::uint64_t decoded_bytes(const LodInfo& lod, bool ambient = false) {
    return std::uint64_t{lod.vertices} * (2 * sizeof(pb_geometry::PbVertex) + 4 + (ambient ? 2 * sizeof(vec4) : 0)) +
           std::uint64_t{lod.indices} * 4;
  }

 private:
  Package() = default;
  Result<void> read_stored(const ChunkEntry& entry, std::vector<std::byte>& out) const;

  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t file_bytes_ = 0;
  PackageInfo info_;
  std::vector<ChunkEntry> entries_;
  std::vector<std::int32_t> lookup_;  // (cluster * lod_count + lod) * kinds + kind -> entry, or -1
  std::int32_t cbh_entry_ = -1;
};

}  // namespace ictinus::streaming
