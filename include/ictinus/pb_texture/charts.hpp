// ictinus/pb_texture/charts.hpp: texture charts with straight boundaries for the
// clusters of a progressive mesh (Sander & Mitchell, "Progressive Buffers", SGP
// 2005, §3.2 and the SIGGRAPH 2006 talk's "Texture parametrization" and "Straight
// texture boundaries").
//
// Each LOD 0 cluster becomes one chart (or several, see 1 and 6), parametrized
// BEFORE simplification:
//   1. disks      a cluster that is not a topological disk (several components,
//                 holes, handles) is split by disk-preserving region growing over
//                 its triangles into charts. By default each becomes a cluster of
//                 its own (a chart is a cluster); with
//                 ChartOptions::several_charts_per_cluster they stay in the
//                 cluster and share its texture (7). Then "ears" (a triangle
//                 sticking into a neighbour by two edges) move to that neighbour,
//                 and "slivers" (regions of at most 16 triangles: what growing
//                 left where it closed around a part, or a part's edge a cluster
//                 cut off) join the neighbour they share most edges with where
//                 the union is still a disk and the neighbour's cluster stays
//                 within the largest input cluster's radius (that radius sets
//                 the smallest safe LOD band, pb_geometry/lod.hpp): each would
//                 cost corners, i.e. vertices no LOD may remove;
//   2. corners    the chart's boundary loop gets corners: vertices where 3+
//                 charts meet, where the neighbour across the boundary changes
//                 (another chart, the mesh border), plus what makes the
//                 embedding valid (see charts.cpp) and four "square" corners;
//   3. outline    the corners are placed on the superellipse |x|^4 + |y|^4 = 1
//                 (a strictly convex, square-like curve), spaced by 3D boundary arc
//                 length; the boundary vertices between two corners lie on the
//                 straight segment between them, spaced by 3D length;
//   4. Tutte      interior vertices by Tutte's barycentric embedding (uniform
//                 weights, Eigen SimplicialLDLT): valid, no flipped triangle, for a
//                 convex outline (Tutte 1963, Floater 2003);
//   5. stretch    the L2 geometric stretch of Sander, Snyder, Gortler & Hoppe
//                 (2001) minimized by per-vertex line searches (random directions
//                 for interior vertices, along their segment for boundary ones),
//                 rejecting every step that flips or degenerates a UV triangle,
//                 coarse-to-fine (their §4): on a simplification of the chart
//                 first, then at each finer level with the removed vertices put
//                 back (stretch.cpp);
//   6. bound      a chart still above ChartOptions::max_stretch (a near-closed
//                 cap, a long tube piece) is split in two (breadth-first halves
//                 from its two farthest-apart triangles), and steps 1 to 5 run
//                 again on the halves and on the charts next to them;
//   7. layout     each cluster's texture side from the texel budget by its area
//                 share (TextureLayout). A cluster of one chart: the chart's
//                 [0, 1]^2 is the texture. Several: the charts are Tetris-packed
//                 (pack.hpp) on the grid of the texture's coarsest texels (its
//                 last mip, or its AO texture's with TextureLayout::occlusion),
//                 each at its area share, a chart's mask being the texels
//                 bilinear filtering may read for it. No texel of that grid
//                 serves two charts, so no mip level ever mixes two charts (every
//                 finer texel lies in one coarsest texel), and baking fills each
//                 chart's texels from that chart only (bake.hpp).
// Chart UVs are in [0, 1]^2, the unit square of the chart's cluster's texture.
//
// A vertex on a chart boundary has one UV per chart. The corners are pinned
// in pb_geometry's simplifier (ChartUvs::pinned), so a boundary vertex only ever
// collapses along its straight segment and the chart outline stays put at every
// LOD: LOD i's texture is mip level i of LOD 0's.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/chart_uvs.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace ictinus::pb_texture {

// The cluster textures' sizes (charts.hpp step 7): bake_textures bakes these.
struct TextureLayout {
  int lod_count = 5;                    // texture LODs (mip levels) to keep charts apart at, 1..16: the mesh's
  bool occlusion = false;               // AO textures will be baked too (half the side: one more level apart)
  std::int64_t texel_budget = 1 << 21;  // about this many LOD 0 texels over all clusters
  int max_size = 1024;                  // largest cluster texture side (power of two)
};

struct ChartOptions {
  // Line-search sweeps per level (hierarchical) or over the chart (single level);
  // 0: keep the Tutte embedding. The default, 2 per level coarse-to-fine, costs
  // about what 8 single-level sweeps cost and ends with lower stretch on every
  // test mesh scripts/setup.sh fetches (docs/pb_texture.md, bench_pb_texture parametrization_*).
  int stretch_passes = 2;
  bool hierarchical = true;  // coarse-to-fine over a simplification of the chart (Sander et al. 2001 §4)
  // Stretch bound: a chart whose optimized L2 stretch is above it is split in two
  // (each half at least 32 triangles) and both halves are re-embedded, for up to
  // max_split_rounds rounds; > 1 (1 is an isometry). Each split costs corners
  // (vertices no LOD removes) and packing space, hence a loose default.
  double max_stretch = 6.0;
  int max_split_rounds = 3;  // 0: never split for stretch (only to make disks)
  // false: every chart is a cluster of its own (a cluster that is not a disk
  // becomes several clusters); true: a cluster keeps its triangles and its
  // charts share its texture (step 7). A scene of many small closed parts (a
  // temple's blocks and drums) keeps its clusters this way instead of turning
  // into thousands of tiny ones; the price is texture space (each chart's
  // texels are kept apart down to the coarsest mip).
  bool several_charts_per_cluster = false;
  TextureLayout texture;
  // Vertices that should not be outline corners (a corner never collapses): the
  // corners a chart is free to place (its four square-like ones, one inside each
  // arc a chord spans, the third of a two-cornered outline) go to the nearest
  // boundary vertex not listed, within an eighth of the loop, or half the arc.
  // Corners where the neighbour across the boundary changes stay where they are.
  // An out-of-core build lists its cut vertices, which collapse along their
  // seams as both cells schedule it.
  std::vector<std::uint32_t> avoid_corners;
  int threads = 0;         // charts in parallel; 0: std::thread::hardware_concurrency
  std::uint32_t seed = 1;  // of the random search directions (results are deterministic for a seed)
};

// One chart: a topological disk of the LOD 0 mesh, in one cluster.
struct Chart {
  std::vector<std::uint32_t> triangles;  // mesh triangle ids
  std::vector<std::uint32_t> vertices;   // mesh vertex ids, sorted
  std::vector<vec2> uvs;                 // beside `vertices`, in [0, 1]^2 of its cluster's texture
  std::vector<std::uint32_t> boundary;   // the boundary loop (mesh vertex ids), counter-clockwise in UV
  std::vector<std::uint32_t> corners;    // the subset of `boundary` that is a polygon corner, in loop order
  double area = 0.0;                     // 3D surface area
  // L2 stretch (Sander et al. 2001 eq. 3), normalized so an isometry gives 1:
  // sqrt(sum_T A3d(T) L2(T)^2 / sum A3d) * sqrt(sum A_uv / sum A3d).
  double stretch_initial = 0.0;  // of the Tutte embedding
  double stretch = 0.0;          // after optimization
  int interior_vertices = 0;
  int levels = 1;  // levels the stretch was optimized on (1: the chart only, no hierarchy)
  // Stretch bound splitting: whether this chart comes from splitting a chart
  // over ChartOptions::max_stretch, and that chart's optimized stretch (the
  // chart's own `stretch` if it was never split).
  bool split = false;
  double stretch_unsplit = 0.0;
  // The index in `vertices` (and `uvs`) of a mesh vertex of this chart (binary
  // search). Precondition: present.
  std::uint32_t local(std::uint32_t vertex) const;
  vec2 uv_of(std::uint32_t vertex) const { return uvs[local(vertex)]; }
};

struct ChartSet {
  std::vector<Chart> charts;
  std::vector<std::uint32_t> triangle_chart;  // per mesh triangle
  std::vector<std::uint32_t> chart_cluster;   // per chart: its cluster (the clusters pb_geometry builds)
  std::vector<int> texture_sizes;             // per cluster: its texture's LOD 0 side (a power of two)
  TextureLayout texture;                      // what the sizes and the layout were made for
  std::uint32_t input_clusters = 0;           // clusters before disk and stretch splitting
  int split_rounds = 0;                       // rounds in which some chart was split for its stretch
  double seconds = 0.0;                       // wall time of build_charts

  std::size_t cluster_count() const { return texture_sizes.size(); }
};

// Triangles of all charts of `mesh` whose UV triangle has signed area <= 0 (float).
std::size_t flipped_uv_triangles(const Mesh& mesh, const ChartSet& charts);

// How much more UV area the chart's triangles cover (each counted positive) than
// its boundary loop encloses, as a fraction of the latter: 0 for an embedding,
// where every point inside the outline is covered once; above 0 where triangles
// flip or fold over one another, which can happen with every triangle positive
// (a vertex whose ring winds around it twice), so that no check of one ring shows it.
double uv_overlap(const Mesh& mesh, const Chart& chart);

// The charts of `mesh` for the LOD 0 clustering `triangle_cluster` (ids in
// [0, cluster_count)). Errors ("mesh: ..."): sizes that do not match, a cluster id
// out of range, an edge of more than two triangles, a linear solve that fails;
// ("options: ...") negative stretch_passes or max_split_rounds, max_stretch <= 1,
// a texture layout out of range; ("layout: ...") a cluster whose charts fit no
// texture up to TextureLayout::max_size.
// Cost: O(T log T) plus the solves (sparse, about O(V^1.5) per chart) and about
// 3 * stretch_passes * O(T) line searches (the levels shrink geometrically);
// each split round re-embeds only the split charts and those touching them.
Result<ChartSet> build_charts(const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                              std::uint32_t cluster_count, const ChartOptions& options = {},
                              const Reporter& reporter = {});

// The chart set as pb_geometry wants it: charts, their clusters, corner UVs, pinned corners.
pb_geometry::ChartUvs to_chart_uvs(const Mesh& mesh, const ChartSet& charts);

// A BuildOptions::chart_uvs provider: builds the charts, keeps them in `*out`
// (for baking after the build), and hands pb_geometry their UVs and clusters.
// Set options.texture.lod_count to the build's lod_count.
pb_geometry::ChartUvProvider chart_uv_provider(std::shared_ptr<ChartSet> out, ChartOptions options = {},
                                               Reporter reporter = {});

// Normalized L2 stretch of the triangles `triangles` of `mesh` under per-corner UVs
// `uv(t, k)` (see Chart::stretch). Infinity if a UV triangle is flipped or degenerate.
double l2_stretch(const Mesh& mesh, std::span<const std::uint32_t> triangles, std::span<const vec2> corner_uvs);

}  // namespace ictinus::pb_texture
