// ictinus/pb_geometry/build.hpp: the progressive-buffer preprocess. Splits a mesh
// into clusters and builds, per cluster, `lod_count` static buffers of which each
// coarser one has about 1/4 of the vertices of the one before (Sander & Mitchell,
// "Progressive Buffers", SGP 2005, §3; the SIGGRAPH 2006 talk, "The progressive
// buffer (PB)").
//
// Stages (modules/pb_geometry/src, one file each):
//   1. clustering.cpp  recursive split of triangle centroids along the longest axis
//                      into spatially compact clusters of about equal size;
//   2. simplify.cpp    the WHOLE mesh decimated level by level with half-edge
//                      collapses (our own edge-collapse loop, Garland-Heckbert quadrics),
//                      constrained so cluster boundaries are simplified once for both
//                      sides, each cluster stops at 1/4 of its vertices, and no
//                      normal or texture-coordinate flips;
//   3. buffers.cpp     per cluster and LOD: fine / coarse / parent buffers and
//                      indices in vertex-cache order (meshoptimizer).
// The result holds the promises of docs/architecture.md "Invariants": a vertex shared by
// two clusters has the same position, normal, UV (with chart UVs: its own UV in
// each chart) and parent in both at every LOD (no cracks), and coarse[j]
// is exactly LOD + 1's fine vertex parent[j] (no pops).
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/chart_uvs.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace ictinus::pb_geometry {

// A locked vertex that collapses after all, into `into` (a neighbour it shares an
// edge with), at the start of simplification step `level` (LOD level -> level + 1):
// how an out-of-core build lets two cells simplify the seam between them alike.
struct ScheduledCollapse {
  std::uint32_t vertex = 0, into = 0;
  int level = 0;
};

struct BuildOptions {
  int lod_count = 5;  // static buffers per cluster, 1..16
  int cluster_triangles =
      8192;  // at most this many input triangles per cluster, >= 16 (8192: room for 4 quarter steps)
  // > 0: clusters are also split until each one's bounding box half-diagonal is at
  // most this (world units). The LOD bands' smallest safe k grows with the largest
  // cluster radius, so a few sprawling clusters (sparse terrain, say) would push every
  // cluster's LOD 0 far out; 0: clusters are bounded by triangle count only.
  float max_cluster_radius = 0.0f;
  int threads = 0;  // per-cluster work (buffers, cache order); 0: std::thread::hardware_concurrency
  // Optional: per-cluster chart UVs that replace the mesh's own UVs in the buffers
  // (the simplifier then keeps them unflipped and keeps chart outlines, see ChartUvs).
  ChartUvProvider chart_uvs;
  // Optional: one (bent normal xyz, ambient occlusion w) per input vertex (e.g.
  // shlight::bake_ambient_occlusion); every LOD's ClusterLod::ambient and
  // ambient_coarse then carry it. Empty: no ambient stream.
  std::span<const vec4> vertex_ambient;
  // Optional: input vertices that never collapse, at any LOD (each stays in every
  // LOD with its own position and is its own parent); each cluster's quarter target
  // is then taken of its other vertices. An out-of-core build locks the vertices on
  // a block cut so the two blocks' borders stay identical (no crack).
  // Ids must be < the mesh's vertex count.
  std::span<const std::uint32_t> locked_vertices;
  // Optional, of locked vertices: each collapses into its neighbour at its level,
  // before any other collapse of that step, wherever the topology allows (a
  // collapse that would break the mesh, leave a cluster without the vertex's
  // parent, or move a chart corner (ChartUvs::pinned) that is more than the tip of
  // one triangle is refused and listed, BuildReport::refused_collapses); the normal and
  // error tests are not applied, since the other side of the seam makes the same
  // collapse without seeing this one.
  std::span<const ScheduledCollapse> scheduled_collapses;
};

// What a build measured, for tools' reports and benchmarks.
struct BuildReport {
  struct Lod {
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    float acmr = 0.0f;
    float atvr = 0.0f;
  };
  struct Cluster {
    std::uint32_t id = 0;
    float radius = 0.0f;
    std::vector<Lod> lods;
  };
  std::size_t input_vertices = 0;
  std::size_t input_triangles = 0;
  std::vector<Cluster> clusters;
  double clustering_seconds = 0.0;
  double chart_seconds = 0.0;  // BuildOptions::chart_uvs (0 without)
  double simplification_seconds = 0.0;
  double buffer_seconds = 0.0;  // per-cluster buffers and vertex-cache order
  double total_seconds = 0.0;
  std::size_t peak_memory_bytes = 0;             // VmHWM of the process after the build (0 where /proc is absent)
  std::vector<std::uint32_t> refused_collapses;  // the vertices of BuildOptions::scheduled_collapses not made
};

// Builds the progressive buffers of `mesh`. Input normals are not used: every
// level's normals are the area-weighted normals of that level's whole mesh, so a
// vertex shared by two clusters has one normal. UVs (when present) stay on the
// vertices and never flip. With options.chart_uvs, the provider's per-chart UVs
// are used instead (a vertex shared by two charts then has one UV, and one buffer
// vertex, per chart), the provider's clusters (ChartUvs::chart_cluster) are built,
// its pinned vertices never collapse, and no collapse flips a UV triangle.
//
// Progress goes to `reporter.progress` under the stages "clustering",
// "simplifying" and "buffers"; `report`, when not null, receives the figures.
// Errors ("mesh: ..."): invalid or empty mesh, a mesh that is not an oriented
// 2-manifold (non-manifold edges or vertices, inconsistent orientation, named with
// the first offending vertices), options out of range, chart UVs of the wrong size,
// not finite or not one per (chart, vertex), chart clusters that do not cover
// [0, N) ("chart uvs: ..."), a locked vertex out
// of range ("locked vertices: ..."), or the provider's error.
// Cost: O(T log T) time, O(T * lod_count) memory for T triangles.
Result<ProgressiveMesh> build_progressive_mesh(const Mesh& mesh, const BuildOptions& options = {},
                                               const Reporter& reporter = {}, BuildReport* report = nullptr);

}  // namespace ictinus::pb_geometry
