// ictinus/streaming/package.hpp: the chunked, out-of-core progressive-buffer
// package (.ipb), its writer and its reader (tier streaming_bake).
//
// The container knows chunks, codecs and checksums; its payloads are bytes. What
// the bytes mean (a pb_geometry cluster, a cbh hierarchy, a pb_texture set) is the
// typed layer's, ictinus::pipeline_io (<ictinus/pipeline/package_io.hpp>). Each
// codec is its own file under modules/streaming/src/codecs/.
//
// A package is a header, the chunks, and a table of contents at the end. Each
// chunk is one (cluster, LOD, kind) buffer, compressed on its own so a loader
// reads exactly what it wants: meshoptimizer's vertex or index codec first where
// it pays, then zstd; each checksummed with XXH64. Layout (little-endian):
//
//   header (48 B)  "IPBS", u32 version (3), u32 chunk_count, u32 reserved,
//                  u64 toc_offset, u64 file_bytes, u64 XXH64(toc), u64 XXH64(header's first 40 bytes)
//   chunks         stored bytes, back to back
//   toc            chunk_count x ChunkEntry (40 B each)
//
// Chunk 0 is the meta chunk (lod count, bounds, every cluster's sphere and per-LOD
// counts, and with textures every cluster's texture size); the kCbh chunk is the
// coarse buffer hierarchy, always resident. Optional texture chunks hold one
// (cluster, LOD) texture each: pb_texture's per-cluster textures, LOD i's being
// mip level i ((size >> i)^2 texels, exactly 1/4 of LOD i - 1's); the meta chunk's
// flags (bit 0 UVs, bit 1 textures, bit 2 occlusion) announce them, and its texture
// section after the cluster table holds u32 occlusion channels, u32 CBH atlas side,
// then per cluster u32 texture side, u32 chart texels, f32 stretch. Flag bit 3
// announces the source frame section after it (u32 up axis, f64 metres per unit). The
// reader trusts nothing it reads: sizes against the file, offsets against the
// chunk area, counts against the meta chunk, every checksum, every decoded size;
// errors name the file and the chunk ("a.ipb: chunk 17 (cluster 3, LOD 1,
// fine vertices): checksum mismatch").
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/frame.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace ictinus::streaming {

// Version 2 added the texture chunks (kinds 8 and 9) and the meta chunk's texture
// section; version 3 the source frame (meta flag bit 3: u32 up axis, f64 metres
// per unit, after the texture section). The reader still reads versions 1 and 2
// (strict subsets).
inline constexpr std::uint32_t kPackageVersion = 3;
inline constexpr std::uint32_t kOldestPackageVersion = 1;

enum class ChunkKind : std::uint8_t {
  kMeta = 0,              // cluster table
  kIndices = 1,           // u32 triangle list into the LOD's fine vertices
  kFineVertices = 2,      // PbVertex
  kCoarseVertices = 3,    // PbVertex, aligned with the fine ones (their parents)
  kParents = 4,           // u32 per fine vertex: its parent in LOD + 1's fine vertices
  kCbh = 5,               // the coarse buffer hierarchy (tree + coarse vertices + indices)
  kAmbient = 6,           // optional, for every cluster LOD or none: vec4 (bent normal, AO) per fine vertex
  kAmbientCoarse = 7,     // ... and its parent's, aligned with the fine vertices
  kTexture = 8,           // optional, for every cluster LOD or none: albedo then normal map, (size >> lod)^2 RGBA8 each
  kTextureOcclusion = 9,  // optional (with kTexture): ((size >> lod) / 2)^2 x occlusion_channels bytes
  kCbhAtlas = 10,         // optional (with kTexture): the CBH's coarse atlas (pb_texture::build_coarse_atlas),
                          // albedo then normal map, cbh_atlas_size^2 RGBA8 each; always resident like kCbh
};
inline constexpr int kChunkKinds = 11;
const char* to_string(ChunkKind kind);

// Bit flags: how a chunk's stored bytes decode (applied in reverse order).
inline constexpr std::uint8_t kCodecZstd = 1;
inline constexpr std::uint8_t kCodecMeshoptVertex = 2;
inline constexpr std::uint8_t kCodecMeshoptIndex = 4;
inline constexpr std::uint8_t kCodecQuantized = 8;  // vertices stored as 16 bytes (see WriteOptions::quantize)
// Texels split into planes (one per channel, per image; the colour image's red and
// blue first made differences from its green, WebP lossless's "subtract green") and each texel replaced by
// its difference from the LOCO-I median predictor of its left, upper and upper-left
// neighbours (Weinberger et al. 2000, "The LOCO-I lossless image compression
// algorithm"), mod 256: lossless, and smooth texture turns into runs of small values
// that zstd packs tightly. Texture chunks only.
inline constexpr std::uint8_t kCodecTexelPredict = 16;

inline constexpr std::uint32_t kNoCluster = 0xffffffffu;  // cluster of the meta and CBH chunks

// The element sizes of the vertex-stream chunks, decoded: a progressive-buffer
// vertex (pb_geometry::PbVertex: position xyz, u, normal xyz, v as floats) and an
// ambient value (bent normal xyz, AO as floats).
inline constexpr std::size_t kVertexBytes = 32;
inline constexpr std::size_t kAmbientBytes = 16;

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
  // With PackageInfo::has_textures (else 0): pb_texture::ClusterTexture's fields.
  int texture_size = 0;  // LOD 0 texture side, a power of two >= 2^(lod_count - 1); LOD l's is size >> l
  std::uint32_t chart_texels = 0;
  float stretch = 1.0f;
};

struct PackageInfo {
  std::uint32_t version = 0;  // of the file's format, kOldestPackageVersion..kPackageVersion
  int lod_count = 0;
  bool has_uvs = false;
  bool has_ambient = false;    // kAmbient / kAmbientCoarse chunks for every cluster LOD
  bool has_textures = false;   // a kTexture chunk for every cluster LOD (ClusterInfo::texture_size)
  int occlusion_channels = 0;  // > 0: a kTextureOcclusion chunk for every cluster LOD, this many channels
  // > 0: a kCbhAtlas chunk of this side, and the CBH's vertex UVs are atlas
  // coordinates (pb_texture::rewrite_coarse_uvs): the coarse buffer draws textured.
  int cbh_atlas_size = 0;
  float max_cluster_radius = 0.0f;
  Aabb bounds;
  SourceFrame source_frame;  // PackageLayout::source_frame; the identity before version 3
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
  // The ambient stream likewise as 8 bytes instead of 16: the bent normal as an
  // octahedral unit direction (2 x 16 bits), AO in 16 bits over [0, 1].
  bool quantize = true;
  bool texel_prediction = true;  // try kCodecTexelPredict before zstd (kept where smaller)
};

struct WriteReport {
  std::uint64_t file_bytes = 0;
  std::uint64_t raw_bytes = 0;  // everything decoded
  std::uint64_t bytes_per_kind[kChunkKinds] = {};
  std::uint64_t chunks = 0;
};

// What a package says about all its clusters, known before the first one is written.
struct PackageLayout {
  // The quantization grid (WriteOptions::quantize): the bounds of the WHOLE mesh,
  // holding every cluster's vertices. One grid for all clusters is what makes a
  // vertex written by two clusters (or two out-of-core blocks) decode bit-identically.
  Aabb bounds;
  int lod_count = 1;  // of every cluster, 1..16
  bool has_uvs = false;
  // Recorded in the meta chunk; negative: the largest radius of the added clusters.
  float max_cluster_radius = -1.0f;
  // The frame the input was in (core/frame.hpp); the geometry is already in the
  // SDK's (+Y up, metres). Recorded when not the identity.
  SourceFrame source_frame;
};

// One cluster's chunks, as bytes: per LOD the decoded buffers (kIndices u32,
// kFineVertices / kCoarseVertices kVertexBytes each, kParents u32, and optionally
// kAmbient / kAmbientCoarse kAmbientBytes each, kTexture the albedo then normal
// texels, kTextureOcclusion). Empty spans of the optional kinds: no such chunk.
struct ClusterChunks {
  struct Lod {
    std::span<const std::byte> indices, fine, coarse, parents;
    std::span<const std::byte> ambient, ambient_coarse;  // both or neither
    std::span<const std::byte> texture, occlusion;       // with texture_size > 0
    float acmr = 0.0f, atvr = 0.0f;
  };
  Sphere bounds;
  // With ClusterInfo's meaning; 0: no texture. The texture chunks must then hold
  // ((texture_size >> lod)^2 x 8) and (((texture_size >> lod) / 2)^2 x occlusion_channels) bytes.
  int texture_size = 0;
  std::uint32_t chart_texels = 0;
  float stretch = 1.0f;
  int occlusion_channels = 0;
  std::vector<Lod> lods;
};

// The one package writer, cluster by cluster, so a caller never holds the whole
// progressive mesh (the out-of-core build). Each add_cluster() compresses and
// writes that cluster's chunks at once and keeps only its meta record (a few dozen
// bytes); finish() writes the meta chunk, the CBH chunk, the table of contents
// (meta chunk listed first, wherever it lies in the file) and the header. Until
// finish() the package is written under a temporary name beside `path`
// (core/output_file.hpp), and the file that was at `path` stays; finish() renames
// it into place, and a writer destroyed unfinished removes it. Not thread-safe.
class Package;

class PackageWriter {
 public:
  // Starts the package that finish() puts at `path`. Errors: it cannot be written; lod_count outside
  // [1, 16]; bounds not finite.
  static Result<PackageWriter> create(const std::filesystem::path& path, const PackageLayout& layout,
                                      const WriteOptions& options = {});

  PackageWriter(PackageWriter&&) noexcept;
  PackageWriter& operator=(PackageWriter&&) noexcept;
  PackageWriter(const PackageWriter&) = delete;
  PackageWriter& operator=(const PackageWriter&) = delete;
  ~PackageWriter();

  // Appends one cluster (exactly layout.lod_count LODs; an ambient stream in every
  // cluster or in none; a texture in every cluster or in none, with the same
  // occlusion channels) and returns its id: 0, 1, ... in call order.
  // Errors: wrong LOD count, buffers of mismatched sizes, texture chunks of the
  // wrong size, a buffer over 1 GiB, a write failure.
  Result<std::uint32_t> add_cluster(const ClusterChunks& cluster);
  // Appends cluster `cluster` of `source` as it is stored there, its chunks copied
  // without decoding (each verified by its checksum) and its meta record taken over:
  // how the out-of-core merge gathers the cells' partial packages. `source` must
  // have this layout's LOD count, bounds (the quantization grid) and UVs. Errors: a
  // layout that differs, a damaged chunk (named by `source`), a write failure.
  Result<std::uint32_t> add_stored_cluster(const Package& source, std::uint32_t cluster);
  std::uint32_t cluster_count() const;

  // Completes the file. `cbh`: the coarse buffer hierarchy chunk, built over the
  // added clusters by id (its bytes are the typed layer's). `atlas` (optional, with
  // textures): the CBH atlas chunk, albedo then normal texels of atlas_size^2 RGBA8
  // each. Errors: an atlas without textures or of bad sides, a write failure, a second call.
  Result<WriteReport> finish(std::span<const std::byte> cbh, std::span<const std::byte> atlas = {}, int atlas_size = 0);

  const PackageLayout& layout() const;
  const WriteOptions& options() const;

 private:
  PackageWriter();
  struct State;
  std::unique_ptr<State> state_;
};

// The values a quantized package (WriteOptions::quantize) decodes vertices to:
// positions on the grid of `bounds` (PackageLayout::bounds), normals through the
// octahedral code; UVs untouched. `vertices` holds kVertexBytes records. For
// buffers stored outside the vertex chunks (the CBH's) that must match them bit
// for bit: no crack, no pop where a cluster moves into the coarse buffer.
void snap_vertices(const Aabb& bounds, std::span<std::byte> vertices);
// The same for ambient values (bent normal xyz, AO w).
void snap_ambient(std::span<vec4> ambient);

// One (cluster, LOD) texture as read from a package.
struct TextureLod {
  Image8 albedo;     // (size >> lod)^2 RGBA8, sRGB-encoded colour
  Image8 normal;     // same side, object-space unit normal as RGBA (n * 0.5 + 0.5) * 255
  Image8 occlusion;  // ((size >> lod) / 2)^2 x PackageInfo::occlusion_channels; empty without occlusion
  std::size_t bytes() const { return albedo.pixels.size() + normal.pixels.size() + occlusion.pixels.size(); }
};

// One cluster LOD's chunks as read from a package: decoded bytes, checked against
// the meta chunk (sizes; indices in range of the LOD's vertices, parents of LOD + 1's).
inline constexpr std::uint32_t kPartTriangles = 128;  // LodChunks::parts

struct LodChunks {
  std::vector<std::byte> indices;       // index_count() x u32
  std::vector<std::byte> fine, coarse;  // vertex_count() x kVertexBytes
  std::vector<std::byte> parents;       // vertex_count() x u32
  std::vector<std::byte> ambient,
      ambient_coarse;  // vertex_count() x kAmbientBytes; empty without PackageInfo::has_ambient
  // With read_lod(..., textures = true) on a package with textures: this LOD's
  // texture, then the next coarser LOD's (the geomorph blends towards it), so a
  // buffer draws on its own; just one at the coarsest LOD. Empty otherwise.
  std::vector<TextureLod> textures;
  // Its triangles in parts of kPartTriangles, in index order (vertex-cache order, so
  // mostly spatial), for occlusion culling: per part the box around its vertices' fine
  // and coarse positions, so around every geomorph of it.
  std::vector<Aabb> parts;
  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(fine.size() / kVertexBytes); }
  std::uint32_t index_count() const { return static_cast<std::uint32_t>(indices.size() / 4); }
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
  // Reads and verifies one chunk's bytes as stored (still encoded): what
  // PackageWriter::add_stored_cluster copies.
  Result<void> read_stored(const ChunkEntry& entry, std::vector<std::byte>& out) const;
  // The chunks of one cluster LOD, checked against the meta chunk (indices in
  // range, parents in range of LOD + 1); with `textures` (and a package that has
  // them) also LodChunks::textures.
  Result<LodChunks> read_lod(std::uint32_t cluster, int lod, bool textures = false) const;
  // One (cluster, LOD) texture. Errors: no textures in the package, no such cluster
  // LOD, a damaged chunk (named).
  Result<TextureLod> read_texture(std::uint32_t cluster, int lod) const;
  // The coarse buffer hierarchy chunk (always there; its bytes are the typed layer's).
  const ChunkEntry& cbh_chunk() const { return entries_[static_cast<std::size_t>(cbh_entry_)]; }
  // The CBH atlas (PackageInfo::cbh_atlas_size > 0): albedo (sRGB) and normal map,
  // each cbh_atlas_size^2 RGBA8. Errors: no atlas, a damaged chunk (named).
  struct CbhAtlas {
    Image8 albedo, normal;
  };
  Result<CbhAtlas> read_cbh_atlas() const;
  // Bytes one cluster LOD takes decoded (fine + coarse + indices + parents, and the
  // ambient stream with `ambient`).
  static std::uint64_t decoded_bytes(const LodInfo& lod, bool ambient = false) {
    return std::uint64_t{lod.vertices} * (2 * kVertexBytes + 4 + (ambient ? 2 * kAmbientBytes : 0)) +
           std::uint64_t{lod.indices} * 4;
  }
  // Bytes one (cluster, LOD) texture takes decoded (albedo, normals, occlusion); 0
  // without textures or out of range.
  std::uint64_t texture_bytes(std::uint32_t cluster, int lod) const;

 private:
  Package() = default;

  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t file_bytes_ = 0;
  PackageInfo info_;
  std::vector<ChunkEntry> entries_;
  std::vector<std::int32_t> lookup_;  // (cluster * lod_count + lod) * kinds + kind -> entry, or -1
  std::int32_t cbh_entry_ = -1;
  std::int32_t atlas_entry_ = -1;
};

}  // namespace ictinus::streaming
