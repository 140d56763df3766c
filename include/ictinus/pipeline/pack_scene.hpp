// ictinus/pipeline/pack_scene.hpp: a mesh file in, a progressive-buffer package
// (.ipb) out: the whole preprocess in the one order every caller needs, in core
// or out of core. The chain (in core):
//
//   1. load          core_io's load_mesh (repairs reported through the Reporter)
//   2. bent normals  optional: shlight's per-vertex AO and bent normals (Embree),
//                    the progressive buffers' ambient stream
//   3. charts        optional (textures): pb_texture's straight-boundary charts,
//                    handed to the build as chart UVs
//   4. LOD chain     pb_geometry's clusters and static buffers
//   5. bake          optional (textures): pb_texture's per-cluster textures, with
//                    shlight's AO texture where asked
//   6. CBH           cbh's tree and coarse buffer; with textures its atlas of the
//                    clusters' coarsest textures, the coarse UVs moved into it
//   7. write         streaming's package (and, with textures, the .ipt beside it)
//
// Out of core (PackOptions::max_memory_bytes): pack_out_of_core streams the mesh
// and builds it in cells instead of steps 1-6 (textures baked cell by cell, into the
// package only; bent normals and AO textures against each cell and its halo, which
// needs bent_normals.max_distance > 0).
// The package is written under a temporary name and renamed when complete.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pipeline/out_of_core.hpp>
#include <ictinus/shlight/bake.hpp>
#include <ictinus/streaming/package.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace ictinus::pipeline {

struct PackOptions {
  // lod_count, cluster_triangles, threads (0: all cores); chart_uvs and
  // vertex_ambient are pack_scene's to set.
  pb_geometry::BuildOptions build;
  // Bent normals and AO per vertex in the ambient stream (shlight, Embree):
  // bent_normals.rays_per_vertex rays each (0: none); threads from `build`. Its seed,
  // max_distance and bias are the AO textures' too. Out of core max_distance must be
  // > 0 (metres, the SDK's frame): the reach of each cell's halo.
  shlight::AoBakeOptions bent_normals{.rays_per_vertex = 0};
  // Straight-boundary charts and baked per-cluster textures, in the package and as OUT.ipt.
  bool textures = false;
  pb_texture::ChartOptions charts;  // with textures; lod_count, threads and occlusion are set from the rest
  pb_texture::MaterialSource material = pb_texture::MaterialSource::kAuto;
  int ao_texture_rays = 0;  // with textures: half-resolution AO textures, rays per texel (0: none)
  bool quantize = true;     // vertices stored as 16 bytes (false: 32-byte floats, lossless)
  // The input's up axis and unit (core/frame.hpp): pack_scene loads it into the
  // SDK's frame (+Y up, metres) and the package records it; pack_mesh, given a mesh
  // already loaded, records it.
  SourceFrame frame;
  bool texture_package = true;  // with textures: also OUT.ipt beside the package (pb_texture's own format)
  // Out of core within about this many bytes (out_of_core.hpp; a file it cannot
  // stream is loaded in core with a warning); 0: in core.
  std::uint64_t max_memory_bytes = 0;
  int jobs = 1;                    // out of core: cells built at once, each in a process of its own
  std::size_t cell_triangles = 0;  // out of core: triangles per cell (0: from max_memory_bytes)
};

// What a pack measured: the figures of ictinus-pack's --report.
struct PackReport {
  bool out_of_core = false;
  std::size_t input_vertices = 0, input_triangles = 0;
  ManifoldRepair repaired;  // what loading the input repaired (pack_mesh: nothing; its mesh is the caller's)
  std::size_t clusters = 0;
  int lod_count = 0;
  float max_cluster_radius = 0.0f;
  // In core: the build's figures per cluster and LOD. Out of core: `out_of_core_report`.
  pb_geometry::BuildReport build;
  OutOfCoreReport out_of_core_report;
  // With textures: per chart, what its parametrization did; the charts' totals,
  // the textures' totals, and flipped UV triangles per LOD counted from the buffers.
  struct Chart {
    std::uint32_t cluster = 0;
    std::size_t triangles = 0, corners = 0;
    double stretch_initial = 0.0, stretch = 0.0, stretch_before_split = 0.0;  // L2 stretch (pb_texture::Chart)
    int levels = 0;
    bool split = false;
    int texture_size = 0;  // its cluster's LOD 0 texture side
  };
  std::vector<Chart> charts;
  std::uint32_t input_clusters = 0;  // before disk and stretch splitting
  std::size_t chart_clusters = 0;    // the clusters built
  int stretch_split_rounds = 0;
  double chart_seconds = 0.0;
  std::vector<std::size_t> flipped_uv_triangles;  // per LOD
  std::vector<std::size_t> texels;                // per LOD, over all clusters
  double texture_efficiency = 0.0;                // TextureSet::efficiency
  double bake_seconds = 0.0;
  streaming::WriteReport package;
  std::filesystem::path texture_package;  // the .ipt written beside, or empty
  double seconds = 0.0;                   // wall time of the whole call
};

// Packs the mesh file `input` into `output` (see the top of this file). Progress
// and warnings go to `reporter` (stages "loading" ... "writing"). Errors name the
// input and the problem: a missing, unreadable or malformed mesh, options out of
// range or that do not go together ("--max-memory" with textures), a stage's own
// error (a non-manifold mesh, a chart layout that does not fit), a package that
// cannot be written. Nothing is left at `output` on error.
Result<PackReport> pack_scene(const std::filesystem::path& input, const std::filesystem::path& output,
                              const PackOptions& options = {}, const Reporter& reporter = {});

// The options pack_scene packs out of core with (all but the work folder's place).
OutOfCoreOptions out_of_core_options(const PackOptions& options);

// pack_scene for a mesh already in memory (a generated scene, a transformed scan):
// steps 2-7, always in core. The mesh is taken by value and freed once the
// textures are baked, so the rest of the chain runs without it. Errors name `subject`.
Result<PackReport> pack_mesh(Mesh mesh, const std::filesystem::path& output, const PackOptions& options = {},
                             const Reporter& reporter = {}, std::string_view subject = "mesh");

}  // namespace ictinus::pipeline
