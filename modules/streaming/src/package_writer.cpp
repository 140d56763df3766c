// streaming_bake: the package writer, cluster by cluster, chunks as bytes.
#include "codecs/codecs.hpp"
#include "format.hpp"

#include <ictinus/core/output_file.hpp>

#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <tuple>
#include <utility>

namespace ictinus::streaming {

using namespace detail;

namespace {

// The UV range of a cluster's vertex chunks (fine and coarse, all LODs): the grid of its quantized UVs.
std::pair<vec2, vec2> uv_range(const ClusterChunks& c) {
  vec2 lo{std::numeric_limits<float>::max()}, hi{std::numeric_limits<float>::lowest()};
  for (const ClusterChunks::Lod& lod : c.lods)
    for (std::span<const std::byte> buffer : {lod.fine, lod.coarse})
      for (std::size_t at = 0; at + kVertexBytes <= buffer.size(); at += kVertexBytes) {
        vec2 uv;
        std::memcpy(&uv.x, buffer.data() + at + 12, 4);  // PbVertex: position xyz, u, normal xyz, v
        std::memcpy(&uv.y, buffer.data() + at + 28, 4);
        lo = glm::min(lo, uv);
        hi = glm::max(hi, uv);
      }
  if (lo.x > hi.x) return {vec2(0.0f), vec2(0.0f)};
  return {lo, hi};
}

}  // namespace

// What the meta chunk records about a cluster, kept after its chunks are written.
struct PackageWriter::State {
  std::filesystem::path path;
  std::unique_ptr<OutputFile> file;  // the package appears under `path` when finished
  std::ofstream out;
  PackageLayout layout;
  WriteOptions options;
  WriteReport report;
  std::vector<ChunkEntry> toc;  // cluster chunks, in file order
  std::uint64_t offset = kHeaderBytes;
  std::vector<ClusterInfo> clusters;
  float max_radius = 0.0f;
  int ambient = -1;             // -1: no cluster yet; else 0 or 1 for all clusters
  int textures = -1;            // the same for textures
  int occlusion_channels = -1;  // ... and for their occlusion (0: none)
  bool finished = false;

  Result<ChunkEntry> add(std::span<const std::byte> raw, std::uint32_t cluster, int lod, ChunkKind kind,
                         std::uint32_t count, const CodecContext& context = {}) {
    if (raw.size() > kMaxRawBytes)
      return make_error(path.string(), std::string(to_string(kind)) + " of cluster " + std::to_string(cluster) +
                                           " is over 1 GiB: split the mesh into smaller clusters");
    const Encoded encoded = encode_chunk(raw, kind, count, options, context);
    ChunkEntry e;
    e.cluster = cluster;
    e.lod = static_cast<std::uint16_t>(lod);
    e.kind = kind;
    e.codec = encoded.codec;
    e.offset = offset;
    e.stored_bytes = static_cast<std::uint32_t>(encoded.stored.size());
    e.raw_bytes = static_cast<std::uint32_t>(raw.size());
    e.count = count;
    e.hash = XXH64(encoded.stored.data(), encoded.stored.size(), 0);
    out.write(reinterpret_cast<const char*>(encoded.stored.data()),
              static_cast<std::streamsize>(encoded.stored.size()));
    if (!out) return make_error(path.string(), "write failed (disk full?)");
    offset += encoded.stored.size();
    report.raw_bytes += raw.size();
    report.bytes_per_kind[static_cast<int>(kind)] += encoded.stored.size();
    return e;
  }

  // Checks one cluster's chunks against the package before any is written.
  Result<void> check(std::uint32_t id, const ClusterChunks& c) const {
    const std::string name = "cluster " + std::to_string(id);
    auto bad = [&](const std::string& what) { return make_error(path.string(), name + what); };
    if (c.lods.size() != std::size_t(layout.lod_count))
      return bad(" has " + std::to_string(c.lods.size()) + " LODs, the package " + std::to_string(layout.lod_count));
    const bool has_ambient = !c.lods.front().ambient.empty();
    if (ambient >= 0 && int(has_ambient) != ambient)
      return bad(std::string(has_ambient ? " has" : " has no") + " ambient stream, unlike cluster 0");
    const bool textured = c.texture_size > 0;
    if (textures >= 0 && int(textured) != textures)
      return bad(std::string(textured ? " has" : " has no") + " texture, unlike cluster 0");
    const int lods = layout.lod_count;
    if (textured) {
      if (!valid_texture_side(c.texture_size, lods))
        return bad(" texture: side " + std::to_string(c.texture_size) + " is not a power of two in [2^" +
                   std::to_string(lods - 1) + ", " + std::to_string(kMaxTextureSize) + "]");
      if (c.occlusion_channels < 0 || c.occlusion_channels > 4)
        return bad(" texture: " + std::to_string(c.occlusion_channels) + " occlusion channels (0 to 4)");
      if (occlusion_channels >= 0 && c.occlusion_channels != occlusion_channels)
        return bad(" texture: " + std::to_string(c.occlusion_channels) + " occlusion channels, cluster 0 has " +
                   std::to_string(occlusion_channels));
    }
    for (int lod = 0; lod < lods; ++lod) {
      const ClusterChunks::Lod& l = c.lods[std::size_t(lod)];
      const std::string at = " LOD " + std::to_string(lod);
      const std::size_t vertices = l.fine.size() / kVertexBytes;
      if (l.fine.size() % kVertexBytes != 0 || l.coarse.size() != l.fine.size() || l.parents.size() != vertices * 4 ||
          l.indices.size() % 4 != 0 || l.ambient.size() != l.ambient_coarse.size() ||
          (has_ambient && l.ambient.size() != vertices * kAmbientBytes) || (!has_ambient && !l.ambient.empty()))
        return bad(at + ": buffers of different sizes");
      if (textured &&
          (l.texture.size() != texture_layout(c.texture_size, lod).bytes() ||
           l.occlusion.size() !=
               (c.occlusion_channels > 0 ? occlusion_layout(c.texture_size, lod, c.occlusion_channels).bytes() : 0)))
        return bad(" texture" + at + ": not two " + std::to_string(c.texture_size >> lod) + "^2 RGBA images" +
                   (c.occlusion_channels > 0 ? " and their occlusion" : ""));
    }
    return {};
  }
};

PackageWriter::PackageWriter() = default;
PackageWriter::PackageWriter(PackageWriter&&) noexcept = default;
PackageWriter& PackageWriter::operator=(PackageWriter&&) noexcept = default;
PackageWriter::~PackageWriter() = default;

const PackageLayout& PackageWriter::layout() const { return state_->layout; }
const WriteOptions& PackageWriter::options() const { return state_->options; }

Result<PackageWriter> PackageWriter::create(const std::filesystem::path& path, const PackageLayout& layout,
                                            const WriteOptions& options) {
  if (layout.lod_count < 1 || layout.lod_count > 16)
    return make_error(path.string(), "LOD count " + std::to_string(layout.lod_count) + " is outside [1, 16]");
  if (!finite(layout.bounds.min) || !finite(layout.bounds.max))
    return make_error(path.string(), "the package bounds are not finite");
  PackageWriter writer;
  writer.state_ = std::make_unique<State>();
  State& s = *writer.state_;
  s.path = path;
  s.layout = layout;
  s.options = options;
  s.file = std::make_unique<OutputFile>(path);
  s.out.open(s.file->temporary(), std::ios::binary | std::ios::trunc);
  if (!s.out) return make_error(path.string(), "cannot be written (does the folder exist?)");
  s.out.write(std::string(kHeaderBytes, '\0').data(), kHeaderBytes);  // patched by finish()
  return writer;
}

std::uint32_t PackageWriter::cluster_count() const { return static_cast<std::uint32_t>(state_->clusters.size()); }

Result<std::uint32_t> PackageWriter::add_cluster(const ClusterChunks& cluster) {
  State& s = *state_;
  const auto id = static_cast<std::uint32_t>(s.clusters.size());
  if (s.finished) return make_error(s.path.string(), "add_cluster after finish");
  if (id == kNoCluster) return make_error(s.path.string(), "too many clusters");
  if (auto r = s.check(id, cluster); !r) return r.error();
  const bool ambient = !cluster.lods.front().ambient.empty(), textured = cluster.texture_size > 0;
  s.ambient = ambient ? 1 : 0;
  s.textures = textured ? 1 : 0;
  if (textured) s.occlusion_channels = cluster.occlusion_channels;
  ClusterInfo info;
  info.bounds = cluster.bounds;
  std::tie(info.uv_min, info.uv_max) = uv_range(cluster);
  const Quantizer quantizer(s.layout.bounds, info.uv_min, info.uv_max);
  for (int lod = 0; lod < s.layout.lod_count; ++lod) {
    const ClusterChunks::Lod& l = cluster.lods[static_cast<std::size_t>(lod)];
    const auto vertices = static_cast<std::uint32_t>(l.fine.size() / kVertexBytes);
    const auto indices = static_cast<std::uint32_t>(l.indices.size() / 4);
    std::vector<std::pair<std::span<const std::byte>, ChunkKind>> buffers = {{l.indices, ChunkKind::kIndices},
                                                                             {l.fine, ChunkKind::kFineVertices},
                                                                             {l.coarse, ChunkKind::kCoarseVertices},
                                                                             {l.parents, ChunkKind::kParents}};
    if (ambient) {
      buffers.push_back({l.ambient, ChunkKind::kAmbient});
      buffers.push_back({l.ambient_coarse, ChunkKind::kAmbientCoarse});
    }
    for (const auto& [raw, kind] : buffers) {
      auto entry =
          s.add(raw, id, lod, kind, kind == ChunkKind::kIndices ? indices : vertices, {.quantizer = &quantizer});
      if (!entry) return entry.error();
      s.toc.push_back(*entry);
    }
    if (textured) {  // beside the LOD's geometry: the loader reads them together
      const TexelLayout texels = texture_layout(cluster.texture_size, lod);
      auto entry = s.add(l.texture, id, lod, ChunkKind::kTexture, std::uint32_t(texels.width * texels.height),
                         {.texels = &texels});
      if (!entry) return entry.error();
      s.toc.push_back(*entry);
      if (cluster.occlusion_channels > 0) {
        const TexelLayout layout = occlusion_layout(cluster.texture_size, lod, cluster.occlusion_channels);
        auto o = s.add(l.occlusion, id, lod, ChunkKind::kTextureOcclusion, std::uint32_t(layout.width * layout.height),
                       {.texels = &layout});
        if (!o) return o.error();
        s.toc.push_back(*o);
      }
    }
    info.lods.push_back({vertices, indices, l.acmr, l.atvr});
  }
  if (textured) {
    info.texture_size = cluster.texture_size;
    info.chart_texels = cluster.chart_texels;
    info.stretch = cluster.stretch;
  }
  s.max_radius = std::max(s.max_radius, cluster.bounds.radius);
  s.clusters.push_back(std::move(info));
  return id;
}

Result<std::uint32_t> PackageWriter::add_stored_cluster(const Package& source, std::uint32_t cluster) {
  State& s = *state_;
  const auto id = static_cast<std::uint32_t>(s.clusters.size());
  const PackageInfo& from = source.info();
  const std::string name = source.path().string();
  if (s.finished) return make_error(s.path.string(), "add_stored_cluster after finish");
  if (id == kNoCluster) return make_error(s.path.string(), "too many clusters");
  if (cluster >= from.clusters.size())
    return make_error(
        name, "has no cluster " + std::to_string(cluster) + " (" + std::to_string(from.clusters.size()) + " clusters)");
  if (from.lod_count != s.layout.lod_count || from.has_uvs != s.layout.has_uvs ||
      from.bounds.min != s.layout.bounds.min || from.bounds.max != s.layout.bounds.max)
    return make_error(name, "was packed with another layout (LOD count, bounds or UVs) than " + s.path.string());
  const ClusterInfo& info = from.clusters[cluster];
  const bool textured = info.texture_size > 0;
  if (s.ambient >= 0 && int(from.has_ambient) != s.ambient)
    return make_error(name, std::string(from.has_ambient ? "has" : "has no") + " ambient stream, unlike cluster 0");
  if (s.textures >= 0 && int(textured) != s.textures)
    return make_error(name, std::string(textured ? "has" : "has no") + " textures, unlike cluster 0");
  if (textured && s.occlusion_channels >= 0 && from.occlusion_channels != s.occlusion_channels)
    return make_error(name, "has " + std::to_string(from.occlusion_channels) + " occlusion channels, cluster 0 " +
                                std::to_string(s.occlusion_channels));
  s.ambient = from.has_ambient ? 1 : 0;
  s.textures = textured ? 1 : 0;
  if (textured) s.occlusion_channels = from.occlusion_channels;
  // In add_cluster's order, so a package gathered from parts is laid out as one written whole.
  std::vector<ChunkKind> kinds = {ChunkKind::kIndices, ChunkKind::kFineVertices, ChunkKind::kCoarseVertices,
                                  ChunkKind::kParents};
  if (from.has_ambient) kinds.insert(kinds.end(), {ChunkKind::kAmbient, ChunkKind::kAmbientCoarse});
  if (textured) kinds.push_back(ChunkKind::kTexture);
  if (textured && from.occlusion_channels > 0) kinds.push_back(ChunkKind::kTextureOcclusion);
  std::vector<std::byte> stored;
  for (int lod = 0; lod < s.layout.lod_count; ++lod)
    for (ChunkKind kind : kinds) {
      const ChunkEntry* entry = source.find(cluster, lod, kind);
      if (!entry)
        return make_error(name, "cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod) + " has no " +
                                    to_string(kind) + " chunk");
      if (auto read = source.read_stored(*entry, stored); !read) return read.error();
      ChunkEntry e = *entry;
      e.cluster = id;
      e.offset = s.offset;
      s.out.write(reinterpret_cast<const char*>(stored.data()), static_cast<std::streamsize>(stored.size()));
      if (!s.out) return make_error(s.path.string(), "write failed (disk full?)");
      s.offset += stored.size();
      s.report.raw_bytes += e.raw_bytes;
      s.report.bytes_per_kind[static_cast<int>(kind)] += stored.size();
      s.toc.push_back(e);
    }
  s.max_radius = std::max(s.max_radius, info.bounds.radius);
  s.clusters.push_back(info);
  return id;
}

Result<WriteReport> PackageWriter::finish(std::span<const std::byte> cbh, std::span<const std::byte> atlas,
                                          int atlas_size) {
  State& s = *state_;
  if (s.finished) return make_error(s.path.string(), "finish called twice");
  s.finished = true;
  const bool has_atlas = atlas_size > 0 || !atlas.empty();
  if (has_atlas) {
    if (s.textures <= 0) return make_error(s.path.string(), "a CBH atlas without cluster textures");
    if (atlas_size < 1 || atlas_size > kMaxTextureSize || atlas.size() != texture_layout(atlas_size, 0).bytes())
      return make_error(s.path.string(), "CBH atlas: not two " + std::to_string(atlas_size) + "^2 RGBA images");
  }
  // The meta chunk (lod count, flags, radius, bounds, then per cluster: sphere, UV range, per-LOD counts).
  ByteWriter w;
  w.put(std::uint32_t(s.layout.lod_count));
  w.put(std::uint32_t(s.clusters.size()));
  const bool textures = s.textures > 0, occlusion = textures && s.occlusion_channels > 0;
  const bool frame = !s.layout.source_frame.identity();
  w.put(std::uint32_t((s.layout.has_uvs ? kMetaHasUvs : 0) | (textures ? kMetaHasTextures : 0) |
                      (occlusion ? kMetaHasOcclusion : 0) | (frame ? kMetaHasFrame : 0)));
  w.put(s.layout.max_cluster_radius >= 0.0f ? s.layout.max_cluster_radius : s.max_radius);
  w.put(s.layout.bounds.min);
  w.put(s.layout.bounds.max);
  for (const ClusterInfo& c : s.clusters) {
    w.put(c.bounds.center);
    w.put(c.bounds.radius);
    w.put(c.uv_min);
    w.put(c.uv_max);
    for (const LodInfo& l : c.lods) {
      w.put(l.vertices);
      w.put(l.indices);
      w.put(l.acmr);
      w.put(l.atvr);
    }
  }
  if (textures) {  // the texture section: occlusion channels, CBH atlas side, then per cluster its texture
    w.put(std::uint32_t(occlusion ? s.occlusion_channels : 0));
    w.put(std::uint32_t(has_atlas ? atlas_size : 0));
    for (const ClusterInfo& c : s.clusters) {
      w.put(std::uint32_t(c.texture_size));
      w.put(c.chart_texels);
      w.put(c.stretch);
    }
  }
  if (frame) {  // the source frame section
    w.put(std::uint32_t(s.layout.source_frame.up));
    w.put(s.layout.source_frame.meters_per_unit);
  }
  auto meta = s.add(w.bytes, kNoCluster, 0, ChunkKind::kMeta, 0);
  if (!meta) return meta.error();
  auto tree = s.add(cbh, kNoCluster, 0, ChunkKind::kCbh, 0);
  if (!tree) return tree.error();
  std::optional<ChunkEntry> atlas_entry;
  if (has_atlas) {
    const TexelLayout layout = texture_layout(atlas_size, 0);
    auto added = s.add(atlas, kNoCluster, 0, ChunkKind::kCbhAtlas, std::uint32_t(layout.width * layout.height),
                       {.texels = &layout});
    if (!added) return added.error();
    atlas_entry = *added;
  }
  // The reader wants the meta chunk first in the table of contents, wherever it lies in the file.
  std::vector<ChunkEntry> toc;
  toc.reserve(s.toc.size() + 3);
  toc.push_back(*meta);
  toc.push_back(*tree);
  if (atlas_entry) toc.push_back(*atlas_entry);
  toc.insert(toc.end(), s.toc.begin(), s.toc.end());
  std::vector<ChunkEntry>().swap(s.toc);

  const std::uint64_t toc_offset = s.offset;
  s.out.write(reinterpret_cast<const char*>(toc.data()), static_cast<std::streamsize>(toc.size() * sizeof(ChunkEntry)));
  const std::uint64_t file_bytes = toc_offset + toc.size() * sizeof(ChunkEntry);
  ByteWriter h;
  h.put(kMagic);
  h.put(kPackageVersion);
  h.put(std::uint32_t(toc.size()));
  h.put(std::uint32_t(0));
  h.put(toc_offset);
  h.put(file_bytes);
  h.put(std::uint64_t(XXH64(toc.data(), toc.size() * sizeof(ChunkEntry), 0)));
  h.put(std::uint64_t(XXH64(h.bytes.data(), h.bytes.size(), 0)));
  s.out.seekp(0);
  s.out.write(reinterpret_cast<const char*>(h.bytes.data()), static_cast<std::streamsize>(h.bytes.size()));
  s.out.close();
  if (!s.out) return make_error(s.path.string(), "write failed (disk full?)");
  if (auto committed = s.file->commit(); !committed) return committed.error();
  s.report.file_bytes = file_bytes;
  s.report.chunks = toc.size();
  return s.report;
}

}  // namespace ictinus::streaming
