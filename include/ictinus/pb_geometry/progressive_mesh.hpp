// ictinus/pb_geometry/progressive_mesh.hpp: the data a progressive-buffer
// preprocess produces and a renderer uploads. Plain data, header-only.
//
// Per cluster, per LOD (0 = finest): a fine vertex buffer, a coarse vertex buffer
// aligned with it (coarse[j] is fine vertex j's parent in LOD + 1, so a vertex
// shader geomorphs with mix(fine[j], coarse[j], t)), an index buffer in
// post-transform-cache order, and parent indices into LOD + 1's fine buffer (the
// "possible improvement" of the talk: fetch the parent instead of storing it twice).
// The coarsest LOD's coarse buffer equals its fine buffer; its parents are itself.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/math.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ictinus::pb_geometry {

// 32 bytes; the GLSL side (shaders/pb_geometry/pb_interface.h) reads it as two vec4s.
struct PbVertex {
  vec3 position;
  float u;
  vec3 normal;
  float v;
};
static_assert(sizeof(PbVertex) == 32 && offsetof(PbVertex, u) == 12 && offsetof(PbVertex, normal) == 16 &&
                  offsetof(PbVertex, v) == 28,
              "PbVertex must match shaders/pb_geometry/pb_interface.h (position_u, normal_v)");

struct ClusterLod {
  std::vector<PbVertex> fine;
  std::vector<PbVertex> coarse;        // same size as fine
  std::vector<std::uint32_t> indices;  // into fine/coarse, 3 per triangle, cache-optimized
  std::vector<std::uint32_t> parent;   // same size as fine: index into LOD + 1's fine buffer
  // Optional (BuildOptions::vertex_ambient), else empty: per fine vertex its bent
  // normal (xyz) and ambient occlusion (w), and beside it its parent's, so the
  // vertex shader geomorphs them like the normals (shlight's ambient term).
  std::vector<vec4> ambient;
  std::vector<vec4> ambient_coarse;
  float acmr = 0.0f;  // average cache miss ratio (meshoptimizer, 16-entry FIFO)
  float atvr = 0.0f;  // average transformed vertex ratio
};

struct Cluster {
  Sphere bounds;                 // holds every LOD's vertices
  std::vector<ClusterLod> lods;  // lods[0] finest; all clusters have the same count
};

struct ProgressiveMesh {
  std::vector<Cluster> clusters;
  int lod_count = 0;
  float max_cluster_radius = 0.0f;  // bounds the LOD band parameters (LodBands::min_k)
  Aabb bounds;
  bool has_uvs = false;
};

// LOD 0's mean edge length, as equilateral triangles of LOD 0's total area
// (LodBands::mean_edge_length): the edge LodBands::screen_k() takes. O(LOD 0's
// triangles); 0 for an empty mesh.
inline float lod0_edge_length(const ProgressiveMesh& mesh) {
  double area = 0.0, triangles = 0.0;
  for (const Cluster& cluster : mesh.clusters) {
    if (cluster.lods.empty()) continue;
    const ClusterLod& lod = cluster.lods.front();
    for (std::size_t i = 0; i + 2 < lod.indices.size(); i += 3) {
      const vec3 a = lod.fine[lod.indices[i]].position, b = lod.fine[lod.indices[i + 1]].position,
                 c = lod.fine[lod.indices[i + 2]].position;
      area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
    }
    triangles += double(lod.indices.size() / 3);
  }
  return LodBands::mean_edge_length(area, triangles);
}

}  // namespace ictinus::pb_geometry
