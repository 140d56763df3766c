// ictinus/cbh/hierarchy.hpp: the coarse buffer hierarchy (CBH) and its per-frame
// cut. Runtime header (GLM + core, whose LOD bands it shares), no
// allocation per frame once a Cut is reserved.
//
// Sander & Mitchell, SIGGRAPH 2006 talk, "Coarse buffer hierarchy (CBH)": the
// coarsest LOD of every cluster lives in one vertex buffer and one index buffer
// that always stay in video memory. A binary tree over the clusters, built
// bottom-up (build.hpp), orders that index buffer so every node covers one
// contiguous index range. Far away, where whole subtrees are at the coarsest LOD,
// one node is one draw call instead of one per cluster.
//
// The cut, from the root: a node outside the frustum is culled; a node whose
// clusters are all at the coarsest LOD is drawn whole from the coarse buffer;
// otherwise its children are visited, and a leaf whose cluster is finer goes to
// its progressive buffers. Clusters a node's sphere holds but the frustum does not
// are drawn with it: a few extra coarse triangles, never a missing one.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/math.hpp>

#include <cstdint>
#include <vector>

namespace ictinus::cbh {

struct Node {
  Sphere bounds;           // holds every cluster below (and every child's sphere)
  std::int32_t left = -1;  // children; -1 for a leaf
  std::int32_t right = -1;
  std::uint32_t first_cluster = 0;  // range of Hierarchy::cluster_order below this node
  std::uint32_t cluster_count = 0;
  std::uint32_t first_index = 0;  // range of the coarse index buffer this node draws
  std::uint32_t index_count = 0;

  bool leaf() const { return left < 0; }
};

struct Hierarchy {
  std::vector<Node> nodes;  // nodes[c] is the leaf of cluster c; inner nodes follow; empty without clusters
  std::int32_t root = -1;
  std::vector<std::uint32_t> cluster_order;  // clusters in leaf order: the order of the coarse index buffer

  std::uint32_t cluster_count() const { return static_cast<std::uint32_t>(cluster_order.size()); }
};

// One draw call of the coarse buffer.
struct DrawRange {
  std::uint32_t first_index = 0;
  std::uint32_t index_count = 0;
  std::int32_t node = -1;  // the first node of the range (for the debug colour)
};

// The cut of one frame: what to draw from the coarse buffer, and which clusters
// draw from their own progressive buffers.
struct Cut {
  std::vector<DrawRange> ranges;             // coarse-buffer draws, adjacent ranges merged
  std::vector<std::uint32_t> fine_clusters;  // visible clusters finer than the coarsest LOD
  std::uint32_t coarse_clusters = 0;         // clusters drawn through `ranges`
  std::uint32_t culled_clusters = 0;         // clusters under culled nodes
  std::vector<std::int32_t> stack;           // traversal scratch

  // Sizes the vectors so select_cut never allocates for this hierarchy.
  void reserve(const Hierarchy& h) {
    ranges.reserve(h.nodes.size());
    fine_clusters.reserve(h.cluster_count());
    stack.reserve(h.nodes.size());
  }
};

// The cut for a camera at `eye` with view frustum `frustum` and LOD bands
// `bands` (bands.lod_count = the progressive mesh's LOD count). A leaf draws
// through the CBH exactly when bands.cluster_lod() of its cluster is the coarsest
// LOD, the test pb_geometry's renderer uses, so a cluster moves between its
// coarsest static buffer and the CBH at the same moment it would switch buffers.
// O(nodes visited); no allocation after cut.reserve(h).
inline void select_cut(const Hierarchy& h, const Frustum& frustum, const LodBands& bands, const vec3& eye, Cut& cut) {
  cut.ranges.clear();
  cut.fine_clusters.clear();
  cut.coarse_clusters = 0;
  cut.culled_clusters = 0;
  if (h.root < 0) return;
  const int coarsest = bands.lod_count - 1;
  const float coarsest_start = bands.band_start(coarsest);
  auto all_coarsest = [&](const Node& n) {
    if (n.leaf()) return bands.cluster_lod(n.bounds, eye) == coarsest;
    // Every cluster's nearest point is at least as far as the node's (its sphere
    // holds theirs): then all of them are in the coarsest band.
    return nearest_point_distance(n.bounds, eye) >= coarsest_start;
  };

  cut.stack.clear();
  cut.stack.push_back(h.root);
  while (!cut.stack.empty()) {
    const std::int32_t id = cut.stack.back();
    cut.stack.pop_back();
    const Node& n = h.nodes[static_cast<std::size_t>(id)];
    if (!frustum.visible(n.bounds)) {
      cut.culled_clusters += n.cluster_count;
      continue;
    }
    if (all_coarsest(n)) {
      // Depth-first order makes siblings adjacent in the index buffer: merge them.
      if (!cut.ranges.empty() && cut.ranges.back().first_index + cut.ranges.back().index_count == n.first_index)
        cut.ranges.back().index_count += n.index_count;
      else
        cut.ranges.push_back({n.first_index, n.index_count, id});
      cut.coarse_clusters += n.cluster_count;
      continue;
    }
    if (n.leaf()) {
      cut.fine_clusters.push_back(h.cluster_order[n.first_cluster]);
      continue;
    }
    // Right first so the left subtree (lower indices) is drawn first.
    cut.stack.push_back(n.right);
    cut.stack.push_back(n.left);
  }
}

}  // namespace ictinus::cbh
