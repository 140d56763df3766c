// ictinus/pipeline/out_of_core.hpp: packing a mesh file whose triangles do not
// fit in memory, block by block (tier pipeline).
//
// The in-core path (load_mesh, pb_geometry::build_progressive_mesh, package_io.hpp's write_package)
// holds the whole mesh, every LOD and the decimation state at once: about 240 bytes
// per input triangle (3.6 GB for the 15M-triangle Parthenon). pack_out_of_core()
// holds, for V vertices and a block of B triangles, about 24 bytes per vertex (the
// position, a normal accumulator and two tags) plus one block's build; the triangles
// live in a temporary file:
//
//   1. scan      one streaming pass over the PLY vertices (bounds, finite check) and
//                faces (fan-triangulated, welded, degenerate ones dropped), the
//                triangles spilled to a temporary file, their centroids counted on
//                a grid over the bounds;
//   2. partition a kd split of that grid, balanced by triangle count, into blocks
//                of at most `block_triangles` (derived from the memory budget), the
//                triangles sorted into per-block runs of the spill file; a vertex
//                used by two blocks is a CUT vertex;
//   3. build     each block in memory with pb_geometry (clusters, LODs, parents,
//                cache order), its cut vertices locked (BuildOptions::
//                locked_vertices): both blocks keep the cut's vertices and edges at
//                every LOD, so they meet without cracks (the block-boundary analogue
//                of the shared cluster boundaries of Sander & Mitchell 2005 §3). A
//                cut vertex gets the normal of the whole input at every LOD, so
//                both sides shade alike. The clusters go to a MeshPackageWriter at once;
//                only their coarsest LODs stay;
//   4. finish    the CBH over the coarsest LODs (cbh::build_coarse_buffer), the meta
//                chunk and the table of contents.
// Positions are quantized on the grid of the global bounds of pass 1 (PackageLayout
// ::bounds), so a cut vertex written by both blocks decodes to the same floats.
//
// Costs: locked cut vertices cannot simplify, so clusters on a cut keep more
// triangles at coarse LODs than in the in-core build (reported per LOD); the
// package has the same LOD 0 triangles as the in-core one.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/streaming/package.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace ictinus::pipeline {

struct OutOfCoreOptions {
  // The memory budget of the whole build, in bytes: it sets the block size after
  // the vertex table is paid for. Too small for the vertex table plus one block of
  // 2 * build.cluster_triangles triangles: an error.
  std::uint64_t max_memory_bytes = std::uint64_t{1500} << 20;
  // Triangles per block; 0: derived from max_memory_bytes (what tools use; tests set
  // it to force a given number of blocks).
  std::size_t block_triangles = 0;
  // lod_count, cluster_triangles and threads are used; chart_uvs, vertex_ambient
  // and locked_vertices must be empty (textures and bent normals need the whole mesh).
  pb_geometry::BuildOptions build;
  streaming::WriteOptions write;
  // Where the work folder of spill files goes ("ictinus-pack-work.tmp-<pid>-<n>");
  // empty: std::filesystem::temp_directory_path(). It is removed when the call
  // returns, on success or error; one a killed run left is removed by the next.
  std::filesystem::path temp_directory;
  // The input's up axis and unit: its points are read into the SDK's frame, and the
  // package records it (core/frame.hpp).
  SourceFrame frame;
};

struct OutOfCoreReport {
  std::size_t input_vertices = 0;      // after welding
  std::size_t input_triangles = 0;     // after fan triangulation, without degenerate ones
  std::size_t welded_vertices = 0;     // vertices merged (bit-identical position and attributes)
  std::size_t removed_degenerate = 0;  // triangles dropped (a repeated index or zero area)
  ManifoldRepair repaired;             // over all blocks (one warning says it)
  std::size_t blocks = 0;              // non-empty blocks built
  std::size_t block_triangles = 0;     // the target per block
  std::size_t largest_block = 0;       // triangles in the largest block
  std::size_t cut_vertices = 0;        // vertices used by more than one block
  std::size_t clusters = 0;
  std::vector<std::size_t> lod_triangles;  // per LOD, over all clusters
  float max_cluster_radius = 0.0f;
  double scan_seconds = 0.0, partition_seconds = 0.0, build_seconds = 0.0, finish_seconds = 0.0;
  double total_seconds = 0.0;
  std::uint64_t spill_bytes = 0;        // temporary file, at its largest
  std::uint64_t peak_memory_bytes = 0;  // peak_resident_bytes() at the end
  streaming::WriteReport package;
};

// Can pack_out_of_core read this file (a .ply, ASCII or binary, either endianness)?
// Other formats go through load_mesh and the in-core build.
bool can_pack_out_of_core(const std::filesystem::path& input);

// Packs the PLY mesh `input` into the package `output` without ever holding all
// its triangles (see the top of this file). Progress under the stages "scanning",
// "partitioning", "building blocks" and "finishing"; one info line per block.
// Errors name the file: missing or unreadable, not a PLY, a header without vertex
// positions or faces, truncated data ("a.ply: truncated in face 1200 of 5000"), a
// non-finite coordinate ("a.ply: vertex 17 has a non-finite coordinate"), an index
// out of range, no triangles, options out of range, a budget too small; a block
// that pb_geometry rejects ("a.ply: block 3: mesh: 2 non-manifold edges ...").
// Cost: O(T log T) time; memory as described above; disk 12 bytes per triangle.
Result<OutOfCoreReport> pack_out_of_core(const std::filesystem::path& input, const std::filesystem::path& output,
                                         const OutOfCoreOptions& options = {}, const Reporter& reporter = {});

// The in-core build's peak for a mesh of `triangles` triangles, in bytes: 235 per
// triangle plus 16 MiB, fitted to ictinus-pack's VmHWM on the procedural Parthenon
// (80 MB at 0.3M triangles, 716 MB at 3M, 3.6 GB at 15M). For messages and reports.
std::uint64_t estimate_in_core_bytes(std::size_t triangles);

}  // namespace ictinus::pipeline
