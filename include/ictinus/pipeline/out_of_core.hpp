// ictinus/pipeline/out_of_core.hpp: packing a mesh file whose triangles do not
// fit in memory, in cells that build independently (tier pipeline).
//
// The in-core path (load_mesh, pb_geometry::build_progressive_mesh, package_io.hpp's write_package)
// holds the whole mesh, every LOD and the decimation state at once: about 240 bytes
// per input triangle (3.6 GB for the 15M-triangle Parthenon). Out of core, the pack
// is three steps over a work folder, each a plain function (and an ictinus-pack
// command), so that any farm can run them:
//
//   plan   plan_cells(): one streaming pass over the file (core/polygon_stream.hpp:
//          PLY face lists or tristrips, OBJ, OFF; glTF through tinygltf where it
//          fits), vertices welded and faces fan-triangulated, degenerate ones
//          dropped, the triangles spilled to a temporary file and their centroids
//          counted on a grid; a kd split of that grid, balanced by triangle count,
//          into cells of at most `cell_triangles`; each cell written as a file of
//          its own (its vertices, triangles and cut vertices with their normals over
//          the whole input), then the job list WORK/plan.json last;
//   cell   build_cell(): one cell alone, from its file: repaired to a manifold,
//          built with pb_geometry (clusters, LODs, parents, cache order) with its cut
//          vertices locked (BuildOptions::locked_vertices), so both cells keep the
//          cut's vertices and edges at every LOD and meet without cracks (the cell-
//          boundary analogue of the shared cluster boundaries of Sander & Mitchell
//          2005, section 3); a cut vertex gets the whole input's normal at every
//          LOD, so both sides shade alike. Written as a partial package (a package of
//          its clusters), its clusters' coarsest LODs and a report, each under a
//          temporary name, the report last: a cell killed half-way leaves no result,
//          and a cell run twice writes the same bytes;
//   merge  merge_cells(): the partial packages' chunks copied as they are stored,
//          in cell order, the CBH built over every cluster's coarsest LOD, the meta
//          chunk and the table of contents.
//
// pack_out_of_core() is the three with OutOfCoreOptions::jobs local processes; the
// package is the same bytes whatever the number of jobs. Positions are quantized on
// the grid of the global bounds of the plan (PackageLayout::bounds), so a cut vertex
// written by two cells decodes to the same floats.
//
// Costs: locked cut vertices cannot simplify, so clusters on a cut keep more
// triangles at coarse LODs than in the in-core build (reported per LOD); the
// package has the same LOD 0 triangles as the in-core one.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/shlight/bake.hpp>
#include <ictinus/streaming/package.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ictinus::pipeline {

struct OutOfCoreOptions {
  // The memory budget of the whole build, in bytes, all processes together: the
  // plan's passes take a quarter of it for their tables (whatever the scan's size);
  // cells are sized from it (at most 1M triangles, about 320 MB to build), and as
  // many of `jobs` build at once as it holds. Too small for a cell of 2 *
  // build.cluster_triangles triangles: an error.
  std::uint64_t max_memory_bytes = std::uint64_t{1500} << 20;
  // Triangles per cell; 0: derived from max_memory_bytes (what tools use; tests set
  // it to force a given number of cells). Never from `jobs`: the package is the same
  // bytes whatever the number of jobs.
  std::size_t cell_triangles = 0;
  // pack_out_of_core: cells built at once, each in a process of its own (1: one
  // after another, in this process), as many as max_memory_bytes holds.
  int jobs = 1;
  // lod_count, cluster_triangles and threads are used; chart_uvs, vertex_ambient
  // and locked_vertices must be empty (the cells set their own).
  pb_geometry::BuildOptions build;
  streaming::WriteOptions write;
  // pack_out_of_core: where its work folder goes ("ictinus-pack-work.tmp-<pid>-<n>");
  // empty: std::filesystem::temp_directory_path(). It is removed when the call
  // returns, on success or error; one a killed run left is removed by the next.
  // plan_cells: where its spill files go; empty: the work folder.
  std::filesystem::path temp_directory;
  // The input's up axis and unit: its points are read into the SDK's frame, and the
  // package records it (core/frame.hpp).
  SourceFrame frame;
  // Cut vertices collapse along their seams, step by step, alike in both cells
  // (plan_cells's seam schedule); false: they stay at full detail at every LOD.
  bool seams_simplify = true;
  // Straight-boundary charts and baked per-cluster textures, cell by cell, into
  // the package (not the .ipt beside it): `charts` as pack_scene takes them, its
  // texel budget for the whole scan (each cell gets its share by triangles);
  // `material`: marble or vertex colours (kAuto: the colours where the file has
  // them), not a base-colour texture.
  bool textures = false;
  pb_texture::ChartOptions charts;
  pb_texture::MaterialSource material = pb_texture::MaterialSource::kAuto;
  // Bent normals and AO per vertex into the ambient stream (bent_normals.rays_per_vertex
  // rays, 0: none) and, with textures, half-resolution AO textures (ao_texture_rays
  // per texel, 0: none), as pack_scene bakes them in core (seed, bias; threads from
  // `build`). A cell casts against its own triangles and its halo, every triangle of
  // the other cells whose box is within bent_normals.max_distance of the cell's box,
  // so the rays' reach must be bounded: max_distance > 0 (the SDK's frame, metres),
  // for the AO textures too. The bias is of the whole scan's diagonal.
  shlight::AoBakeOptions bent_normals{.rays_per_vertex = 0};
  int ao_texture_rays = 0;
  // false: no halo, each cell casts against its own triangles only (what the halo is
  // for: the test's control).
  bool ao_halo = true;
};

// What plan_cells() measured (also in WORK/plan.json).
struct PlanReport {
  std::size_t input_vertices = 0;      // after welding
  std::size_t input_triangles = 0;     // after fan triangulation, without degenerate ones
  std::size_t welded_vertices = 0;     // vertices merged (bit-identical position and attributes)
  std::size_t removed_degenerate = 0;  // triangles dropped (a repeated index or zero area)
  std::size_t cells = 0;               // non-empty cells, numbered 0..cells-1
  std::size_t cell_triangles = 0;      // the target per cell
  std::size_t largest_cell = 0;        // triangles in the largest cell
  std::size_t cut_vertices = 0;        // vertices used by more than one cell
  std::size_t moved_ears = 0;          // triangles moved across a cut, off its jagged edge
  std::size_t seam_collapses = 0;      // cut vertices the schedule lets collapse along their seam
  std::size_t halo_triangles = 0;      // with AO: the cells' halos, summed (a triangle is in each halo it reaches)
  std::size_t largest_halo = 0;        // with AO: triangles in the largest halo
  double scan_seconds = 0.0, partition_seconds = 0.0, total_seconds = 0.0;
  std::uint64_t spill_bytes = 0;        // temporary files, at their largest
  std::uint64_t cell_file_bytes = 0;    // the cells' files in the work folder
  std::uint64_t peak_memory_bytes = 0;  // peak_resident_bytes() at the end
};

// What build_cell() measured (also in WORK/cell-NNNNN.json).
struct CellReport {
  std::uint32_t cell = 0;
  std::size_t triangles = 0, vertices = 0;
  std::size_t locked_vertices = 0;  // the cut, after the repair's copies
  std::size_t seam_collapses = 0;   // of them, collapsed along their seam as scheduled
  std::size_t halo_triangles = 0;   // with AO: the other cells' triangles its rays were cast against too
  // Scheduled, but the topology in this cell did not allow it: the plan's vertex ids,
  // sorted. Settling fixes them on their seams (settle_cells).
  std::vector<std::uint32_t> refused;
  // Cut vertices on a corner of the cell's texture charts, which never collapse in
  // it whatever the schedule (sorted plan ids): fixed too where their seam is
  // scheduled again, so that the next schedule does not ask it.
  std::vector<std::uint32_t> pinned;
  ManifoldRepair repaired;
  std::size_t clusters = 0;
  std::vector<std::size_t> lod_triangles;  // per LOD, over the cell's clusters
  std::uint64_t package_bytes = 0;         // the partial package
  double seconds = 0.0;
  double ao_seconds = 0.0;              // of `seconds`: the AO casters' scenes and rays
  std::uint64_t peak_memory_bytes = 0;  // of the process that built it
};

struct OutOfCoreReport {
  PlanReport plan;
  // The plan's options: LOD count, quantized vertices, the memory budget.
  int lod_count = 0;
  bool quantized = true;
  std::uint64_t max_memory_bytes = 0;
  std::vector<CellReport> cells;  // in cell order
  ManifoldRepair repaired;        // over all cells (one warning says it)
  // Seam vertices fixed because a cell could not collapse them as scheduled, and
  // the rounds of rebuilt cells that took (merge_cells).
  std::size_t seam_exceptions = 0;
  int seam_rounds = 0;
  // The merged build, as the in-core pack reports it: per cluster its radius and per
  // LOD its vertices, triangles, ACMR and ATVR (from the partial packages' meta).
  pb_geometry::BuildReport build;
  std::size_t clusters = 0;
  std::vector<std::size_t> lod_triangles;  // per LOD, over all clusters
  float max_cluster_radius = 0.0f;
  int jobs = 1;
  double cells_seconds = 0.0;  // wall time of all the cells (pack_out_of_core)
  double merge_seconds = 0.0, total_seconds = 0.0;
  // The largest sum of resident memory over the processes running at one time:
  // the plan's and the merge's peak, and while cells build, this process's memory
  // plus the peaks of the `jobs` largest cells (an upper bound).
  std::uint64_t peak_memory_bytes = 0;
  streaming::WriteReport package;
};

// The reports as JSON objects (text, one line): as plan.json and the cells' report
// files hold them, and as ictinus-pack's --report embeds them.
std::string to_json(const PlanReport& report);
std::string to_json(const CellReport& report);

// Can the out-of-core path read this file (.ply .obj .off; .gltf .glb within the
// budget)? Anything else goes through load_mesh and the in-core build.
bool can_pack_out_of_core(const std::filesystem::path& input);

// The job list of a work folder, as plan_cells() wrote it.
struct Plan {
  std::filesystem::path input;  // as given to plan_cells
  std::uint32_t cells = 0;
  std::string id;  // hex digest of the plan: the cells' results carry it
  PlanReport report;
};
// Reads WORK/plan.json. Errors: no plan there ("WORK: no plan.json: run ictinus-pack
// plan first"), a plan of another format version, a damaged one.
Result<Plan> read_plan(const std::filesystem::path& work);

// Step 1: scans `input` and writes its cells and the job list into the folder `work`
// (created if absent; a previous plan there is replaced). Progress under "scanning",
// "welding", "dereferencing", "partitioning" and "writing cells". Errors name the file: missing or unreadable,
// malformed (the parser's message: "a.ply: truncated in face 1200 of 5000", "a.ply:
// vertex 17 has a non-finite coordinate"), no triangles, options out of range, a
// budget too small for one cell, a disk too full for the spill files.
// Cost: O(T) passes over spill files (no table over the whole scan is held: memory
// is a quarter of max_memory_bytes, at least 64 KB, at most 1 GB); disk at its
// largest about 120 bytes per triangle of spill (PlanReport::spill_bytes), in
// OutOfCoreOptions::temp_directory, and the cells' files (about 20 bytes per triangle).
Result<PlanReport> plan_cells(const std::filesystem::path& input, const std::filesystem::path& work,
                              const OutOfCoreOptions& options = {}, const Reporter& reporter = {});

// Step 2: builds cell `cell` of the plan in `work` (options from the plan; `threads`:
// worker threads, 0: all cores). A cell whose result is already complete is not
// built again (its report is returned). Errors: no such cell ("WORK: cell 12: the
// plan has 8 cells, 0 to 7"), a damaged or foreign cell file, a cell pb_geometry
// rejects ("WORK: cell 3: mesh: 2 non-manifold edges ...").
Result<CellReport> build_cell(const std::filesystem::path& work, std::uint32_t cell, int threads = 0,
                              const Reporter& reporter = {});

// What one round of settle_cells() did.
struct SettleReport {
  // The cells to build again (build_cell) before the next round, ascending: both
  // cells of every seam scheduled again this round, or those an earlier round left
  // to be built again and are not yet. Empty: the seams are settled.
  std::vector<std::uint32_t> rebuild;
  std::size_t fixed = 0;       // seam vertices this round fixed
  std::size_t exceptions = 0;  // all fixed so far (WORK/exceptions.json)
};

// Between steps 2 and 3, for a driver that builds the cells itself (a farm): one
// round of settling the seams. A scheduled collapse that one cell of its seam made
// and the other refused would open a crack, so a seam where either cell refused one
// gets the refused vertices fixed (WORK/exceptions.json), with the chart corners
// either cell pinned on it (CellReport::pinned), and is scheduled again as chains
// that end at them; both its cells must be built again (build_cell does, their
// results being stale). Call it after every cell is built, build the cells it
// lists, and call it again until it lists none (a round only fixes more, so this
// ends: 1 or 2 rounds); merge_cells then finds nothing to settle. Cheap: it reads
// the cells' reports. Errors: a cell not built or damaged, named as merge_cells
// names it.
Result<SettleReport> settle_cells(const std::filesystem::path& work, const Reporter& reporter = {});

// Step 3: merges every cell of the plan in `work` into the package `output`, after
// settling the seams (rounds of settle_cells, the cells listed built here, one
// after another).
// Errors name the cell: not built ("cell 3 is not built: run ictinus-pack cell WORK
// 3"), built for another plan, a partial package damaged (its chunk named).
// Nothing is written at `output` on error.
Result<OutOfCoreReport> merge_cells(const std::filesystem::path& work, const std::filesystem::path& output,
                                    const Reporter& reporter = {});

// The three steps in a temporary work folder, the cells in `options.jobs` processes.
// Progress under the plan's stages, "building cells" and "merging"; errors as above.
Result<OutOfCoreReport> pack_out_of_core(const std::filesystem::path& input, const std::filesystem::path& output,
                                         const OutOfCoreOptions& options = {}, const Reporter& reporter = {});

// The in-core build's peak for a mesh of `triangles` triangles, in bytes: 235 per
// triangle plus 16 MiB, fitted to ictinus-pack's VmHWM on the procedural Parthenon
// (80 MB at 0.3M triangles, 716 MB at 3M, 3.6 GB at 15M). For messages and reports.
std::uint64_t estimate_in_core_bytes(std::size_t triangles);

}  // namespace ictinus::pipeline
