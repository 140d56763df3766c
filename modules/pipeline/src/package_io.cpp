// pipeline_io: clusters, the CBH and textures as the container's chunks, and back.
#include <ictinus/pipeline/package_io.hpp>

#include <ictinus/core/bytes.hpp>

#include <algorithm>
#include <cstring>
#include <span>
#include <string>

namespace ictinus::pipeline {

namespace {

// A texture chunk's (and the CBH atlas chunk's) bytes: the albedo, then the normal map.
std::vector<std::byte> albedo_then_normal(const Image8& albedo, const Image8& normal) {
  std::vector<std::byte> bytes(albedo.pixels.size() + normal.pixels.size());
  std::memcpy(bytes.data(), albedo.pixels.data(), albedo.pixels.size());
  std::memcpy(bytes.data() + albedo.pixels.size(), normal.pixels.data(), normal.pixels.size());
  return bytes;
}

template <class T>
std::vector<T> typed(const std::vector<std::byte>& bytes) {
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

// Checks the shape of one cluster's images (LOD counts, square RGBA8, one occlusion
// channel count) before they become chunks; the container checks their sides
// against the texture's. Returns the occlusion channel count (0: none).
Result<int> check_texture(const std::filesystem::path& path, int lods, std::uint32_t id,
                          const pb_texture::ClusterTexture& t) {
  const std::string name = "cluster " + std::to_string(id) + " texture";
  if (int(t.albedo.size()) != lods || int(t.normal.size()) != lods ||
      (!t.occlusion.empty() && int(t.occlusion.size()) != lods))
    return make_error(path.string(), name + ": " + std::to_string(t.albedo.size()) + " albedo, " +
                                         std::to_string(t.normal.size()) + " normal and " +
                                         std::to_string(t.occlusion.size()) + " occlusion LODs, the package has " +
                                         std::to_string(lods));
  const int channels = t.occlusion.empty() ? 0 : std::max(t.occlusion.front().channels, 1);
  for (int lod = 0; lod < lods; ++lod) {
    const auto l = std::size_t(lod);
    for (const Image8* image : {&t.albedo[l], &t.normal[l]})
      if (image->width != image->height || image->channels != 4)
        return make_error(path.string(), name + " LOD " + std::to_string(lod) + ": not a square RGBA image");
    if (channels > 0 && (t.occlusion[l].width != t.occlusion[l].height || channels > 4 ||
                         (!t.occlusion[l].pixels.empty() && t.occlusion[l].channels != channels)))
      return make_error(path.string(), name + " LOD " + std::to_string(lod) +
                                           ": occlusion is not a square image of 1 to 4 channels, as at LOD 0");
  }
  return channels;
}

// The CBH chunk: node count, root, nodes, leaf order, vertices, indices, ambient.
std::vector<std::byte> cbh_chunk(const cbh::CoarseBuffer& coarse) {
  ByteWriter w;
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
  w.put_all(std::span<const pb_geometry::PbVertex>(coarse.vertices));
  w.put(std::uint32_t(coarse.indices.size()));
  w.put_all(std::span<const std::uint32_t>(coarse.indices));
  w.put(std::uint32_t(coarse.ambient.size()));
  w.put_all(std::span<const vec4>(coarse.ambient));
  return std::move(w.bytes);
}

}  // namespace

// ---- writing --------------------------------------------------------------------

Result<MeshPackageWriter> MeshPackageWriter::create(const std::filesystem::path& path,
                                                    const streaming::PackageLayout& layout,
                                                    const streaming::WriteOptions& options) {
  auto writer = streaming::PackageWriter::create(path, layout, options);
  if (!writer) return writer.error();
  return MeshPackageWriter(std::move(*writer), path);
}

Result<std::uint32_t> MeshPackageWriter::add_cluster(const pb_geometry::Cluster& cluster,
                                                     const pb_texture::ClusterTexture* texture) {
  const int lods = writer_.layout().lod_count;
  streaming::ClusterChunks chunks;
  chunks.bounds = cluster.bounds;
  // Each LOD's texture chunk is its albedo then its normal map, one buffer.
  std::vector<std::vector<std::byte>> texels;
  if (texture) {
    if (cluster.lods.size() == std::size_t(lods)) {  // else the container names the LOD count
      auto channels = check_texture(path_, lods, writer_.cluster_count(), *texture);
      if (!channels) return channels.error();
      chunks.occlusion_channels = *channels;
    }
    chunks.texture_size = texture->size;
    chunks.chart_texels = static_cast<std::uint32_t>(texture->chart_texels);
    chunks.stretch = texture->stretch;
  }
  for (std::size_t lod = 0; lod < cluster.lods.size(); ++lod) {
    const pb_geometry::ClusterLod& l = cluster.lods[lod];
    streaming::ClusterChunks::Lod& c = chunks.lods.emplace_back();
    c.indices = std::as_bytes(std::span(l.indices));
    c.fine = std::as_bytes(std::span(l.fine));
    c.coarse = std::as_bytes(std::span(l.coarse));
    c.parents = std::as_bytes(std::span(l.parent));
    c.ambient = std::as_bytes(std::span(l.ambient));
    c.ambient_coarse = std::as_bytes(std::span(l.ambient_coarse));
    c.acmr = l.acmr;
    c.atvr = l.atvr;
    if (texture && lod < texture->albedo.size()) {
      c.texture = texels.emplace_back(albedo_then_normal(texture->albedo[lod], texture->normal[lod]));
      if (chunks.occlusion_channels > 0) c.occlusion = std::as_bytes(std::span(texture->occlusion[lod].pixels));
    }
  }
  return writer_.add_cluster(chunks);
}

Result<streaming::WriteReport> MeshPackageWriter::finish(const cbh::CoarseBuffer& coarse, const Image8* atlas_albedo,
                                                         const Image8* atlas_normal) {
  const std::size_t n = writer_.cluster_count();
  if (coarse.tree.nodes.size() != (n == 0 ? 0 : 2 * n - 1) || coarse.tree.cluster_order.size() != n)
    return make_error(path_.string(), "the coarse buffer hierarchy has " +
                                          std::to_string(coarse.tree.cluster_order.size()) + " clusters, the package " +
                                          std::to_string(n));
  std::vector<std::byte> cbh;
  if (writer_.options().quantize) {
    cbh::CoarseBuffer snapped = coarse;
    streaming::snap_vertices(writer_.layout().bounds, std::as_writable_bytes(std::span(snapped.vertices)));
    streaming::snap_ambient(snapped.ambient);
    cbh = cbh_chunk(snapped);
  } else {
    cbh = cbh_chunk(coarse);
  }
  if (!atlas_albedo != !atlas_normal) return make_error(path_.string(), "CBH atlas: an albedo without a normal map");
  if (!atlas_albedo) return writer_.finish(cbh);
  const Image8 &albedo = *atlas_albedo, &normal = *atlas_normal;
  if (albedo.width != albedo.height || normal.width != albedo.width || normal.height != albedo.height ||
      albedo.channels != 4 || normal.channels != 4)
    return make_error(path_.string(), "CBH atlas: not two " + std::to_string(albedo.width) + "^2 RGBA images");
  return writer_.finish(cbh, albedo_then_normal(albedo, normal), albedo.width);
}

Result<streaming::WriteReport> write_package(const std::filesystem::path& path,
                                             const pb_geometry::ProgressiveMesh& mesh, const cbh::CoarseBuffer& coarse,
                                             const streaming::WriteOptions& options, const PackageTextures& textures,
                                             const Reporter& reporter, const SourceFrame& source_frame) {
  const pb_texture::TextureSet* set = textures.set;
  if (set && (set->clusters.size() != mesh.clusters.size() || set->lod_count != mesh.lod_count))
    return make_error(path.string(), "textures: " + std::to_string(set->clusters.size()) + " clusters of " +
                                         std::to_string(set->lod_count) + " LODs for a mesh of " +
                                         std::to_string(mesh.clusters.size()) + " clusters of " +
                                         std::to_string(mesh.lod_count));
  auto writer = MeshPackageWriter::create(
      path, {mesh.bounds, mesh.lod_count, mesh.has_uvs, mesh.max_cluster_radius, source_frame}, options);
  if (!writer) return writer.error();
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    if (auto added = writer->add_cluster(mesh.clusters[c], set ? &set->clusters[c] : nullptr); !added)
      return added.error();
    reporter.report("packing", float(c + 1) / float(mesh.clusters.size()));
  }
  return writer->finish(coarse, textures.atlas_albedo, textures.atlas_normal);
}

// ---- reading ----------------------------------------------------------------------

LodBuffers to_buffers(streaming::LodChunks chunks) {
  LodBuffers out;
  out.fine = typed<pb_geometry::PbVertex>(chunks.fine);
  out.coarse = typed<pb_geometry::PbVertex>(chunks.coarse);
  out.indices = typed<std::uint32_t>(chunks.indices);
  out.parent = typed<std::uint32_t>(chunks.parents);
  out.ambient = typed<vec4>(chunks.ambient);
  out.ambient_coarse = typed<vec4>(chunks.ambient_coarse);
  out.textures = std::move(chunks.textures);
  return out;
}

Result<LodBuffers> read_lod(const streaming::Package& package, std::uint32_t cluster, int lod, bool textures) {
  auto chunks = package.read_lod(cluster, lod, textures);
  if (!chunks) return chunks.error();
  return to_buffers(std::move(*chunks));
}

Result<cbh::CoarseBuffer> read_cbh(const streaming::Package& package) {
  const streaming::ChunkEntry& e = package.cbh_chunk();
  auto raw = package.read_raw(e);
  if (!raw) return raw.error();
  const std::string where = package.path().string();
  auto bad = [&](const std::string& what) { return make_error(where, package.describe(e) + ": " + what); };
  ByteReader r{*raw};
  cbh::CoarseBuffer out;
  out.lod_count = package.info().lod_count;
  std::uint32_t node_count = 0;
  if (!r.get(node_count) || !r.get(out.tree.root)) return bad("too short");
  const std::size_t n = package.info().clusters.size();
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

Result<pb_texture::TextureSet> read_textures(const streaming::Package& package) {
  const streaming::PackageInfo& info = package.info();
  if (!info.has_textures) return make_error(package.path().string(), "the package has no textures");
  pb_texture::TextureSet set;
  set.lod_count = info.lod_count;
  set.clusters.resize(info.clusters.size());
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c) {
    pb_texture::ClusterTexture& t = set.clusters[c];
    t.size = info.clusters[c].texture_size;
    t.chart_texels = info.clusters[c].chart_texels;
    t.stretch = info.clusters[c].stretch;
    for (int lod = 0; lod < info.lod_count; ++lod) {
      auto texture = package.read_texture(c, lod);
      if (!texture) return texture.error();
      t.albedo.push_back(std::move(texture->albedo));
      t.normal.push_back(std::move(texture->normal));
      if (info.occlusion_channels > 0) t.occlusion.push_back(std::move(texture->occlusion));
    }
  }
  return set;
}

Result<pb_geometry::ProgressiveMesh> read_mesh(const streaming::Package& package) {
  const streaming::PackageInfo& info = package.info();
  pb_geometry::ProgressiveMesh mesh;
  mesh.lod_count = info.lod_count;
  mesh.has_uvs = info.has_uvs;
  mesh.max_cluster_radius = info.max_cluster_radius;
  mesh.bounds = info.bounds;
  mesh.clusters.resize(info.clusters.size());
  for (std::uint32_t c = 0; c < mesh.clusters.size(); ++c) {
    mesh.clusters[c].bounds = info.clusters[c].bounds;
    for (int lod = 0; lod < info.lod_count; ++lod) {
      auto buffers = read_lod(package, c, lod);
      if (!buffers) return buffers.error();
      pb_geometry::ClusterLod l;
      l.fine = std::move(buffers->fine);
      l.coarse = std::move(buffers->coarse);
      l.indices = std::move(buffers->indices);
      l.parent = std::move(buffers->parent);
      l.ambient = std::move(buffers->ambient);
      l.ambient_coarse = std::move(buffers->ambient_coarse);
      l.acmr = info.clusters[c].lods[static_cast<std::size_t>(lod)].acmr;
      l.atvr = info.clusters[c].lods[static_cast<std::size_t>(lod)].atvr;
      mesh.clusters[c].lods.push_back(std::move(l));
    }
  }
  return mesh;
}

float lod0_edge_length(const streaming::PackageInfo& info, const cbh::CoarseBuffer& coarse) {
  double area = 0.0;
  for (std::size_t i = 0; i + 2 < coarse.indices.size(); i += 3) {
    const vec3 a = coarse.vertices[coarse.indices[i]].position, b = coarse.vertices[coarse.indices[i + 1]].position,
               c = coarse.vertices[coarse.indices[i + 2]].position;
    area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
  }
  double triangles = 0.0;
  for (const streaming::ClusterInfo& c : info.clusters)
    if (!c.lods.empty()) triangles += double(c.lods.front().indices / 3);
  return LodBands::mean_edge_length(area, triangles);
}

}  // namespace ictinus::pipeline
