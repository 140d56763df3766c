// streaming_bake: the package reader that trusts nothing.
#include "codecs/codecs.hpp"
#include "format.hpp"

#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>

namespace ictinus::streaming {

using namespace detail;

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
    case ChunkKind::kTexture:
      return "texture";
    case ChunkKind::kTextureOcclusion:
      return "texture occlusion";
    case ChunkKind::kCbhAtlas:
      return "CBH atlas";
  }
  return "unknown";
}

namespace {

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

// A texture (or CBH atlas) chunk's bytes, the albedo then the normal map, as two side^2 RGBA8 images.
void split_albedo_normal(const std::vector<std::byte>& raw, int side, Image8& albedo, Image8& normal) {
  albedo = Image8(side, side, 4);
  normal = Image8(side, side, 4);
  const std::size_t half = raw.size() / 2;
  std::memcpy(albedo.pixels.data(), raw.data(), half);
  std::memcpy(normal.pixels.data(), raw.data() + half, half);
}

}  // namespace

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
    atlas_entry_ = o.atlas_entry_;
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
  // What the codecs need from the meta chunk: the cluster's quantization grid, a texture's layout.
  std::optional<Quantizer> quantizer;
  if ((e.codec & kCodecQuantized) && e.cluster < info_.clusters.size())
    quantizer.emplace(info_.bounds, info_.clusters[e.cluster].uv_min, info_.clusters[e.cluster].uv_max);
  std::optional<TexelLayout> texels;
  // open() admits texel prediction on texture chunks of a textured package only.
  const bool atlas = e.kind == ChunkKind::kCbhAtlas;
  if ((e.codec & kCodecTexelPredict) && info_.has_textures &&
      (atlas ? info_.cbh_atlas_size > 0 : e.cluster < info_.clusters.size())) {
    const int size = atlas ? info_.cbh_atlas_size : info_.clusters[e.cluster].texture_size;
    texels = e.kind == ChunkKind::kTextureOcclusion ? occlusion_layout(size, e.lod, info_.occlusion_channels)
                                                    : texture_layout(size, atlas ? 0 : e.lod);
  }
  auto raw = decode_chunk(std::move(stored), e,
                          {.quantizer = quantizer ? &*quantizer : nullptr, .texels = texels ? &*texels : nullptr});
  if (!raw) return make_error(path_.string(), describe(e) + ": " + raw.error().message);
  return raw;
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
  ByteReader h{header};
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
  if (version < kOldestPackageVersion || version > kPackageVersion)
    return make_error(name, "package version " + std::to_string(version) + ", this reader reads versions " +
                                std::to_string(kOldestPackageVersion) + " to " + std::to_string(kPackageVersion));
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
        e.raw_bytes > kMaxRawBytes || static_cast<int>(e.kind) >= kChunkKinds || (e.codec & ~kKnownCodecs) != 0 ||
        ((e.codec & kCodecQuantized) && e.kind != ChunkKind::kFineVertices && e.kind != ChunkKind::kCoarseVertices &&
         e.kind != ChunkKind::kAmbient && e.kind != ChunkKind::kAmbientCoarse) ||
        ((e.codec & kCodecTexelPredict) && e.kind != ChunkKind::kTexture && e.kind != ChunkKind::kTextureOcclusion &&
         e.kind != ChunkKind::kCbhAtlas))
      return make_error(name, p.describe(e) + ": entry out of range");
  }

  // The meta chunk: lod count, bounds, clusters.
  const ChunkEntry& meta_entry = p.entries_[0];
  if (meta_entry.kind != ChunkKind::kMeta) return make_error(name, "chunk 0 is not the meta chunk");
  auto meta = p.read_raw(meta_entry);
  if (!meta) return meta.error();
  ByteReader m{*meta};
  std::uint32_t lod_count = 0, cluster_count = 0, flags = 0;
  PackageInfo& info = p.info_;
  info.version = version;
  if (!m.get(lod_count) || !m.get(cluster_count) || !m.get(flags) || !m.get(info.max_cluster_radius) ||
      !m.get(info.bounds.min) || !m.get(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": too short");
  if (!finite(info.bounds.min) || !finite(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": non-finite bounds");
  if (lod_count < 1 || lod_count > 16) return make_error(name, p.describe(meta_entry) + ": bad LOD count");
  const bool textured = flags & kMetaHasTextures;
  const std::size_t per_cluster = 32 + std::size_t{lod_count} * 16 + (textured ? 12 : 0);  // an upper bound
  if (cluster_count > (meta->size() - m.at) / per_cluster)
    return make_error(name, p.describe(meta_entry) + ": " + std::to_string(cluster_count) + " clusters do not fit");
  info.lod_count = static_cast<int>(lod_count);
  info.has_uvs = flags & kMetaHasUvs;
  info.has_textures = textured;
  const std::uint32_t known = kMetaHasUvs | kMetaHasTextures | kMetaHasOcclusion | (version >= 3 ? kMetaHasFrame : 0);
  if ((flags & ~known) != 0 || (!textured && (flags & kMetaHasOcclusion)))
    return make_error(name, p.describe(meta_entry) + ": unknown flags");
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
  if (textured) {
    std::uint32_t channels = 0;
    if (!m.get(channels) || channels > 4 || (channels > 0) != bool(flags & kMetaHasOcclusion))
      return make_error(name, p.describe(meta_entry) + ": bad texture section");
    info.occlusion_channels = static_cast<int>(channels);
    std::uint32_t atlas = 0;
    if (!m.get(atlas) || atlas > std::uint32_t(kMaxTextureSize))
      return make_error(name, p.describe(meta_entry) + ": bad CBH atlas side");
    info.cbh_atlas_size = static_cast<int>(atlas);
    for (std::uint32_t c = 0; c < cluster_count; ++c) {
      ClusterInfo& ci = info.clusters[c];
      std::uint32_t side = 0;
      if (!m.get(side) || !m.get(ci.chart_texels) || !m.get(ci.stretch))
        return make_error(name, p.describe(meta_entry) + ": too short");
      if (!valid_texture_side(side, int(lod_count)))
        return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has a bad texture side " +
                                    std::to_string(side));
      // Infinite where a chart has a flipped or degenerate UV triangle (pb_texture::Chart::stretch).
      if (std::isnan(ci.stretch) || ci.stretch < 0.0f)
        return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has a bad stretch " +
                                    std::to_string(ci.stretch));
      ci.texture_size = static_cast<int>(side);
    }
  }
  if (flags & kMetaHasFrame) {
    std::uint32_t up = 0;
    double metres = 0.0;
    if (!m.get(up) || !m.get(metres) || up > std::uint32_t(Axis::kNegZ) || !std::isfinite(metres) || metres <= 0.0)
      return make_error(name, p.describe(meta_entry) + ": bad source frame");
    info.source_frame = {Axis(up), metres};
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
    if (e.kind == ChunkKind::kCbhAtlas && e.cluster == kNoCluster && p.atlas_entry_ < 0 && info.cbh_atlas_size > 0) {
      const auto side = std::uint64_t(info.cbh_atlas_size);
      if (e.count != side * side || e.raw_bytes != side * side * 8)
        return make_error(name, p.describe(e) + ": size does not match the meta chunk");
      p.atlas_entry_ = static_cast<std::int32_t>(i);
      continue;
    }
    if (e.kind == ChunkKind::kMeta || e.kind == ChunkKind::kCbh || e.kind == ChunkKind::kCbhAtlas ||
        e.cluster >= cluster_count || e.lod >= lod_count)
      return make_error(name, p.describe(e) + ": unexpected chunk");
    const LodInfo& l = info.clusters[e.cluster].lods[e.lod];
    std::uint32_t want = e.kind == ChunkKind::kIndices ? l.indices : l.vertices;
    const bool ambient = e.kind == ChunkKind::kAmbient || e.kind == ChunkKind::kAmbientCoarse;
    std::uint64_t element = e.kind == ChunkKind::kFineVertices || e.kind == ChunkKind::kCoarseVertices ? 32
                            : ambient                                                                  ? 16
                                                                                                       : 4;
    if (e.kind == ChunkKind::kTexture || e.kind == ChunkKind::kTextureOcclusion) {
      // Texels per image, as the meta chunk's texture section says.
      const bool occlusion = e.kind == ChunkKind::kTextureOcclusion;
      if (!info.has_textures || (occlusion && info.occlusion_channels == 0))
        return make_error(name, p.describe(e) + ": unexpected chunk (the meta chunk lists no such textures)");
      const int texture_side = info.clusters[e.cluster].texture_size;
      const TexelLayout layout = occlusion ? occlusion_layout(texture_side, e.lod, info.occlusion_channels)
                                           : texture_layout(texture_side, e.lod);
      want = static_cast<std::uint32_t>(layout.width * layout.height);
      element = layout.channels * layout.images;
    }
    info.has_ambient = info.has_ambient || ambient;
    if (e.count != want || std::uint64_t{e.count} * element != e.raw_bytes)
      return make_error(name, p.describe(e) + ": size does not match the meta chunk");
    std::int32_t& slot =
        p.lookup_[(std::size_t{e.cluster} * lod_count + e.lod) * kChunkKinds + static_cast<std::size_t>(e.kind)];
    if (slot >= 0) return make_error(name, p.describe(e) + ": duplicate chunk");
    slot = static_cast<std::int32_t>(i);
  }
  if (p.cbh_entry_ < 0) return make_error(name, "no coarse buffer hierarchy chunk");
  if (info.cbh_atlas_size > 0 && p.atlas_entry_ < 0)
    return make_error(name, "no CBH atlas chunk (the meta chunk lists one)");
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
  if (info.has_textures)
    for (std::uint32_t c = 0; c < cluster_count; ++c)
      for (std::uint32_t lod = 0; lod < lod_count; ++lod)
        for (ChunkKind kind : {ChunkKind::kTexture, ChunkKind::kTextureOcclusion})
          if ((kind == ChunkKind::kTexture || info.occlusion_channels > 0) && !p.find(c, static_cast<int>(lod), kind))
            return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                        to_string(kind) + " chunk (the meta chunk lists textures)");
  return p;
}

std::uint64_t Package::texture_bytes(std::uint32_t cluster, int lod) const {
  if (!info_.has_textures || cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count) return 0;
  const int size = info_.clusters[cluster].texture_size;
  return texture_layout(size, lod).bytes() +
         (info_.occlusion_channels > 0 ? occlusion_layout(size, lod, info_.occlusion_channels).bytes() : 0);
}

Result<TextureLod> Package::read_texture(std::uint32_t cluster, int lod) const {
  if (!info_.has_textures) return make_error(path_.string(), "the package has no textures");
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count)
    return make_error(path_.string(), "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
  const int side = info_.clusters[cluster].texture_size >> lod;
  auto raw = read_raw(*find(cluster, lod, ChunkKind::kTexture));  // open() checked it is there, of this size
  if (!raw) return raw.error();
  TextureLod out;
  split_albedo_normal(*raw, side, out.albedo, out.normal);
  if (info_.occlusion_channels > 0) {
    const int o = occlusion_side(info_.clusters[cluster].texture_size, lod);
    auto occlusion = read_raw(*find(cluster, lod, ChunkKind::kTextureOcclusion));
    if (!occlusion) return occlusion.error();
    out.occlusion = Image8(o, o, info_.occlusion_channels);
    if (!occlusion->empty()) std::memcpy(out.occlusion.pixels.data(), occlusion->data(), occlusion->size());
  }
  return out;
}

Result<Package::CbhAtlas> Package::read_cbh_atlas() const {
  if (atlas_entry_ < 0) return make_error(path_.string(), "the package has no CBH atlas");
  auto raw = read_raw(entries_[static_cast<std::size_t>(atlas_entry_)]);  // open() checked its size
  if (!raw) return raw.error();
  CbhAtlas out;
  split_albedo_normal(*raw, info_.cbh_atlas_size, out.albedo, out.normal);
  return out;
}

Result<LodChunks> Package::read_lod(std::uint32_t cluster, int lod, bool textures) const {
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count)
    return make_error(path_.string(), "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
  LodChunks out;
  auto read_into = [&](ChunkKind kind, std::vector<std::byte>& bytes) -> Result<void> {
    auto raw = read_raw(*find(cluster, lod, kind));  // open() checked it is there, of the meta chunk's size
    if (!raw) return raw.error();
    bytes = std::move(*raw);
    return {};
  };
  if (auto r = read_into(ChunkKind::kIndices, out.indices); !r) return r.error();
  if (auto r = read_into(ChunkKind::kFineVertices, out.fine); !r) return r.error();
  if (auto r = read_into(ChunkKind::kCoarseVertices, out.coarse); !r) return r.error();
  if (auto r = read_into(ChunkKind::kParents, out.parents); !r) return r.error();
  if (info_.has_ambient) {
    if (auto r = read_into(ChunkKind::kAmbient, out.ambient); !r) return r.error();
    if (auto r = read_into(ChunkKind::kAmbientCoarse, out.ambient_coarse); !r) return r.error();
  }
  // Every index a vertex of this LOD, every parent one of the next coarser LOD's.
  auto in_range = [](const std::vector<std::byte>& u32s, std::uint32_t limit) {
    for (std::size_t at = 0; at + 4 <= u32s.size(); at += 4) {
      std::uint32_t i;
      std::memcpy(&i, u32s.data() + at, 4);
      if (i >= limit) return false;
    }
    return true;
  };
  if (!in_range(out.indices, out.vertex_count()))
    return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kIndices)) + ": index out of range");
  const std::uint32_t parent_vertices = info_.clusters[cluster].lods[std::min(lod + 1, info_.lod_count - 1)].vertices;
  if (!in_range(out.parents, parent_vertices))
    return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kParents)) + ": parent out of range");
  const auto position = [](const std::vector<std::byte>& vertices, std::uint32_t v) {
    vec3 p;  // a vertex's first 12 bytes (PbVertex::position)
    std::memcpy(&p, vertices.data() + std::size_t(v) * kVertexBytes, sizeof p);
    return p;
  };
  const std::uint32_t triangles = out.index_count() / 3;
  out.parts.resize((triangles + kPartTriangles - 1) / kPartTriangles);
  for (std::uint32_t i = 0; i < 3 * triangles; ++i) {
    std::uint32_t v;
    std::memcpy(&v, out.indices.data() + std::size_t(i) * sizeof v, sizeof v);
    Aabb& part = out.parts[i / (3 * kPartTriangles)];
    part.expand(position(out.fine, v));
    part.expand(position(out.coarse, v));
  }
  if (textures && info_.has_textures)
    for (int l = lod; l <= std::min(lod + 1, info_.lod_count - 1); ++l) {
      auto texture = read_texture(cluster, l);
      if (!texture) return texture.error();
      out.textures.push_back(std::move(*texture));
    }
  return out;
}

}  // namespace ictinus::streaming
