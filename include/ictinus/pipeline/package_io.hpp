// ictinus/pipeline/package_io.hpp: the typed package layer (tier pipeline_io).
// streaming_bake's container stores bytes; this is where they become, and come
// back as, pb_geometry clusters, the cbh hierarchy and pb_texture textures. The
// chunk layouts are docs/file_formats.md's: a vertex chunk is PbVertex records, an
// index or parent chunk u32s, an ambient chunk vec4s, a texture chunk the albedo
// then the normal map texels, the CBH chunk the tree, then its vertices, indices
// and ambient.
#pragma once

#include <ictinus/cbh/coarse_buffer.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>
#include <ictinus/pb_texture/texture_set.hpp>
#include <ictinus/streaming/package.hpp>

#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

namespace ictinus::pipeline {

static_assert(sizeof(pb_geometry::PbVertex) == streaming::kVertexBytes);
static_assert(sizeof(vec4) == streaming::kAmbientBytes);

// ---- writing --------------------------------------------------------------------

// What a package holds beside the mesh and its CBH. Not owned.
struct PackageTextures {
  // Per-cluster textures (pb_texture::bake_textures of the same clusters and LOD
  // count): one kTexture chunk per (cluster, LOD), plus one kTextureOcclusion chunk
  // where the set carries ambient occlusion textures.
  const pb_texture::TextureSet* set = nullptr;
  // Optional, with `set`: the CBH atlas (pb_texture::build_coarse_atlas's albedo and
  // normal map, side^2 RGBA8 each), the always-resident kCbhAtlas chunk, so the
  // coarse buffer draws textured too. The coarse buffer's UVs must then be atlas
  // coordinates already (pb_texture::rewrite_coarse_uvs).
  const Image8* atlas_albedo = nullptr;
  const Image8* atlas_normal = nullptr;
};

// streaming::PackageWriter fed typed clusters: a caller never holds the whole
// progressive mesh (the out-of-core build, out_of_core.hpp). Not thread-safe.
class MeshPackageWriter {
 public:
  static Result<MeshPackageWriter> create(const std::filesystem::path& path, const streaming::PackageLayout& layout,
                                          const streaming::WriteOptions& options = {});

  // Appends one cluster (exactly layout.lod_count LODs; an ambient stream in every
  // cluster or in none; a texture, as pb_texture bakes it, in every cluster or in
  // none) and returns its id: 0, 1, ... in call order. Errors: wrong LOD count,
  // buffers of mismatched sizes, a texture of the wrong sides or LOD count, a
  // buffer over 1 GiB, a write failure.
  Result<std::uint32_t> add_cluster(const pb_geometry::Cluster& cluster,
                                    const pb_texture::ClusterTexture* texture = nullptr);
  // A cluster of another package as it is stored there (streaming::PackageWriter::
  // add_stored_cluster): the out-of-core merge of the cells' partial packages.
  Result<std::uint32_t> add_stored_cluster(const streaming::Package& source, std::uint32_t cluster) {
    return writer_.add_stored_cluster(source, cluster);
  }
  std::uint32_t cluster_count() const { return writer_.cluster_count(); }

  // Completes the file. `coarse` must be built over the added clusters, by id; with
  // a quantized package its positions, normals and ambient are stored as the static
  // buffers decode them (streaming::snap_vertices), so a cluster moving from its
  // coarsest buffer into the CBH keeps every shared vertex bit for bit. Errors: a
  // CBH of another cluster count, an atlas without textures or of bad sides, a
  // write failure, a second call.
  Result<streaming::WriteReport> finish(const cbh::CoarseBuffer& coarse, const Image8* atlas_albedo = nullptr,
                                        const Image8* atlas_normal = nullptr);

 private:
  MeshPackageWriter(streaming::PackageWriter writer, std::filesystem::path path)
      : writer_(std::move(writer)), path_(std::move(path)) {}
  streaming::PackageWriter writer_;
  std::filesystem::path path_;
};

// Writes `mesh`, its coarse buffer hierarchy `coarse` and optionally `textures` to
// `path` (replacing it once complete): a MeshPackageWriter fed the mesh's clusters
// in order. `source_frame`: the frame the mesh was loaded from, recorded.
// Errors: the file cannot be written; textures of another cluster or LOD count; a
// buffer over 1 GiB.
Result<streaming::WriteReport> write_package(const std::filesystem::path& path,
                                             const pb_geometry::ProgressiveMesh& mesh, const cbh::CoarseBuffer& coarse,
                                             const streaming::WriteOptions& options = {},
                                             const PackageTextures& textures = {}, const Reporter& reporter = {},
                                             const SourceFrame& source_frame = {});

// ---- reading ----------------------------------------------------------------------

// One cluster LOD's buffers, typed.
struct LodBuffers {
  std::vector<pb_geometry::PbVertex> fine;
  std::vector<pb_geometry::PbVertex> coarse;
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> parent;
  std::vector<vec4> ambient, ambient_coarse;    // empty without PackageInfo::has_ambient
  std::vector<streaming::TextureLod> textures;  // as streaming::LodChunks::textures
};
LodBuffers to_buffers(streaming::LodChunks chunks);
// Package::read_lod, typed.
Result<LodBuffers> read_lod(const streaming::Package& package, std::uint32_t cluster, int lod, bool textures = false);
// The coarse buffer hierarchy, its structure checked (children before parents,
// ranges inside the buffers, indices inside the vertices). Errors name the chunk.
Result<cbh::CoarseBuffer> read_cbh(const streaming::Package& package);
// Every texture, as the pb_texture set it was written from. Errors: no textures, a
// damaged chunk (named).
Result<pb_texture::TextureSet> read_textures(const streaming::Package& package);
// Everything, as one in-memory progressive mesh.
Result<pb_geometry::ProgressiveMesh> read_mesh(const streaming::Package& package);

// LOD 0's mean edge length, estimated without reading LOD 0: the coarse buffer's
// surface area (simplification keeps the surface) over LOD 0's triangle count (the
// package's index counts), as equilateral triangles (LodBands::mean_edge_length). The
// edge LodBands::screen_k() takes; pb_geometry::lod0_edge_length is the same for an
// in-memory mesh, exactly. 0 without triangles.
float lod0_edge_length(const streaming::PackageInfo& info, const cbh::CoarseBuffer& coarse);

}  // namespace ictinus::pipeline
