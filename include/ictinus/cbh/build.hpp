// ictinus/cbh/build.hpp: building the coarse buffer hierarchy (preprocess,
// tier cbh_bake).
//
// Tree: bottom-up greedy merging, as in the talk ("Coarse buffer hierarchy"):
// repeatedly merge the pair of nodes whose merged bounding sphere is smallest.
// Candidates are only near neighbours (the k nearest sphere centres of each node,
// inherited by merged nodes), held in a priority queue, so the build is
// O(n k log n) instead of the O(n^2) of comparing all pairs; if the candidate
// graph runs dry before one root remains, the neighbours of the surviving nodes
// are recomputed.
#pragma once

#include <ictinus/cbh/coarse_buffer.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace ictinus::cbh {

struct TreeOptions {
  int neighbours = 8;  // candidate partners per node (k of the k nearest centres)
};

// The tree over `clusters` (one sphere per cluster). `index_counts[c]`, when given
// (same size), is cluster c's coarse index count: node index ranges are then those
// of an index buffer laid out in Hierarchy::cluster_order. No clusters: an empty
// hierarchy (root -1). Every sphere must be finite with radius >= 0.
// Guarantees: every cluster in exactly one leaf; a node's sphere contains its
// children's (tested with the expression |c - c_child| + r_child <= r in float);
// every node's clusters and indices are contiguous.
Hierarchy build_hierarchy(std::span<const Sphere> clusters, std::span<const std::uint32_t> index_counts = {},
                          const TreeOptions& options = {});

// Builds the tree over mesh's cluster spheres and gathers the coarsest LODs.
// UVs are copied as they are (a CBH atlas rewrites them; see docs/cbh.md).
// Errors: a cluster without LODs, non-finite bounds.
Result<CoarseBuffer> build_coarse_buffer(const pb_geometry::ProgressiveMesh& mesh, const TreeOptions& options = {});

}  // namespace ictinus::cbh
