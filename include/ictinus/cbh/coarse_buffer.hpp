// ictinus/cbh/coarse_buffer.hpp: the coarse buffer as plain data, what
// cbh_bake builds (build.hpp), packages store and cbh_gl draws. Runtime header
// (core, pb_geometry's vertex).
#pragma once

#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <cstdint>
#include <vector>

namespace ictinus::cbh {

// The coarse buffer: the coarsest LOD of every cluster in one vertex and one
// index buffer (indices already absolute), laid out in the tree's cluster order.
struct CoarseBuffer {
  Hierarchy tree;
  int lod_count = 1;  // of the progressive mesh: these are its LOD lod_count - 1
  std::vector<pb_geometry::PbVertex> vertices;
  std::vector<vec4> ambient;  // beside `vertices` when the mesh has an ambient stream (bent normal, AO), else empty
  std::vector<std::uint32_t> indices;
  std::vector<std::uint32_t> cluster_first_index;  // per cluster id: its range in `indices`
  std::vector<std::uint32_t> cluster_index_count;
};

}  // namespace ictinus::cbh
