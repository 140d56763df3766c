// The preprocess stages of build.cpp, one source file each. Private to the module.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <thread>
#include <vector>

namespace ictinus::pb_geometry::detail {

// ---- clustering.cpp ----------------------------------------------------------

// One cluster id per triangle of `mesh`, ids 0..cluster_count-1, each cluster at
// most `max_triangles` triangles and spatially compact. O(T log T).
struct Clustering {
  std::vector<std::uint32_t> triangle_cluster;
  std::uint32_t cluster_count = 0;
};
Clustering cluster_triangles(const Mesh& mesh, std::size_t max_triangles, float max_radius = 0.0f);

// ---- simplify.cpp ------------------------------------------------------------

// One level of the whole mesh: per cluster its triangles (global vertex ids, 3 per
// triangle, in a deterministic order) and the level's vertex normals.
struct Level {
  std::vector<std::vector<std::uint32_t>> cluster_triangles;
  std::vector<std::vector<vec2>> cluster_corner_uvs;  // beside cluster_triangles; empty without UVs
  std::vector<vec3> normals;                          // per global vertex; meaningful for vertices used at this level
};

// The global level-by-level decimation. Holds the indexed mesh being decimated
// between levels.
class Simplifier {
 public:
  // Errors: the mesh is not an oriented 2-manifold ("mesh: 3 non-manifold edges
  // (first at vertices 12-40)").
  // `corner_uvs`: 3 per triangle (one UV per (cluster, vertex)), or empty for none;
  // `pinned`: vertices that never collapse (chart corners); `locked`: vertices that
  // never collapse and are left out of their clusters' quarter targets (an
  // out-of-core block's cut: the cluster still quarters its other vertices).
  // `scheduled`: locked vertices that collapse after all, each at the start of its
  // level's simplify_level (BuildOptions::scheduled_collapses).
  static Result<std::unique_ptr<Simplifier>> create(const Mesh& mesh, const Clustering& clustering,
                                                    std::vector<vec2> corner_uvs = {},
                                                    std::span<const std::uint32_t> pinned = {},
                                                    std::span<const std::uint32_t> locked = {},
                                                    std::span<const ScheduledCollapse> scheduled = {});
  ~Simplifier();

  Level current_level() const;

  // Decimates the current level into the next: each cluster to about 1/4 of its
  // vertices, or not at all once it could not reach that. Returns, per global
  // vertex, the vertex it collapsed into (itself if it survived).
  std::vector<std::uint32_t> simplify_level(const Reporter& reporter, int level, int level_count);

  // The vertices of the scheduled collapses so far that the topology refused.
  const std::vector<std::uint32_t>& refused_collapses() const;

 private:
  struct Impl;
  explicit Simplifier(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ---- buffers.cpp -------------------------------------------------------------

// A cluster's LOD in vertex-cache order: which global vertices, in local order,
// and the local index buffer. A local vertex is a (chart, global vertex) pair: a
// vertex on a seam between two charts of the cluster is two local vertices, one
// per chart UV (without charts every triangle is chart 0).
struct OrderedLod {
  std::vector<std::uint32_t> vertices;  // global ids, local order
  std::vector<std::uint32_t> charts;    // beside `vertices`: the chart of each
  std::vector<std::uint32_t> indices;   // local
  std::vector<vec2> uvs;                // per local vertex: its UV in its chart (empty without UVs)
  float acmr = 0.0f;
  float atvr = 0.0f;
  // Local index of (chart, global vertex) (binary search); UINT32_MAX if absent.
  std::uint32_t local_index(std::uint32_t chart, std::uint32_t global) const;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted;  // ((chart << 32) | global, local)
};

// `triangle_charts`: one chart id per triangle (3 indices), or empty (all chart 0);
// `corner_uvs`: beside `triangles` (one per index), or empty.
OrderedLod order_cluster_lod(std::span<const std::uint32_t> triangles,
                             std::span<const std::uint32_t> triangle_charts = {},
                             std::span<const vec2> corner_uvs = {});

// Fills the buffers of one cluster LOD. `coarse` and `coarse_normals` are LOD + 1's;
// null for the coarsest LOD (coarse = fine, parents = self). `collapsed_into` maps a
// global vertex of this level to its parent's global id; a vertex's parent is the
// parent's vertex in the same chart.
// `ambient`: per global vertex (bent normal, AO), or empty.
void fill_cluster_lod(ClusterLod& out, const OrderedLod& fine, std::span<const vec3> fine_normals,
                      const OrderedLod* coarse, std::span<const vec3> coarse_normals,
                      std::span<const std::uint32_t> collapsed_into, const Mesh& mesh, std::span<const vec4> ambient);

}  // namespace ictinus::pb_geometry::detail
