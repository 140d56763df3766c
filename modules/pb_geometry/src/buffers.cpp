// Buffers: one cluster LOD's static buffers (Sander & Mitchell 2005 §3, the talk's
// "Static buffers"): triangles in post-transform-cache order, vertices in first-use
// order, and beside each fine vertex its parent in the next coarser LOD, both as an
// index into that LOD's fine buffer and as a copy (the coarse buffer), so the vertex
// shader geomorphs with mix(fine[j], coarse[j], t).
//
// Cache order: meshoptimizer's meshopt_optimizeVertexCache (Tom Forsyth, "Linear-Speed
// Vertex Cache Optimisation", 2006), then meshopt_optimizeVertexFetchRemap; ACMR/ATVR
// from meshopt_analyzeVertexCache with a 16-entry FIFO.
#include "stages.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <numeric>

namespace ictinus::pb_geometry::detail {

namespace {
constexpr unsigned kCacheSize = 16;
}

std::uint32_t OrderedLod::local_index(std::uint32_t chart, std::uint32_t global) const {
  const std::uint64_t key = (std::uint64_t(chart) << 32) | global;
  auto it = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(key, 0u));
  return it != sorted.end() && it->first == key ? it->second : UINT32_MAX;
}

OrderedLod order_cluster_lod(std::span<const std::uint32_t> triangles, std::span<const std::uint32_t> triangle_charts,
                             std::span<const vec2> corner_uvs) {
  OrderedLod lod;
  auto key_of = [&](std::size_t i) {
    const std::uint64_t chart = triangle_charts.empty() ? 0u : triangle_charts[i / 3];
    return (chart << 32) | triangles[i];
  };
  std::vector<std::uint64_t> keys(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) keys[i] = key_of(i);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  lod.indices.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    lod.indices[i] = std::uint32_t(std::lower_bound(keys.begin(), keys.end(), key_of(i)) - keys.begin());
  const std::size_t vertex_count = keys.size();
  std::vector<unsigned int> remap(vertex_count);
  std::iota(remap.begin(), remap.end(), 0u);
  if (!lod.indices.empty()) {
    meshopt_optimizeVertexCache(lod.indices.data(), lod.indices.data(), lod.indices.size(), vertex_count);
    meshopt_optimizeVertexFetchRemap(remap.data(), lod.indices.data(), lod.indices.size(), vertex_count);
    meshopt_remapIndexBuffer(lod.indices.data(), lod.indices.data(), lod.indices.size(), remap.data());
    const meshopt_VertexCacheStatistics stats =
        meshopt_analyzeVertexCache(lod.indices.data(), lod.indices.size(), vertex_count, kCacheSize, 0, 0);
    lod.acmr = stats.acmr;
    lod.atvr = stats.atvr;
  }
  lod.vertices.resize(vertex_count);
  lod.charts.resize(vertex_count);
  lod.sorted.resize(vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    lod.vertices[remap[v]] = std::uint32_t(keys[v]);
    lod.charts[remap[v]] = std::uint32_t(keys[v] >> 32);
    lod.sorted[v] = {keys[v], remap[v]};  // keys are sorted
  }
  if (!corner_uvs.empty()) {
    lod.uvs.assign(vertex_count, vec2(0.0f));
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      const std::uint64_t key = key_of(i);
      lod.uvs[lod.local_index(std::uint32_t(key >> 32), std::uint32_t(key))] = corner_uvs[i];
    }
  }
  return lod;
}

void fill_cluster_lod(ClusterLod& out, const OrderedLod& fine, std::span<const vec3> fine_normals,
                      const OrderedLod* coarse, std::span<const vec3> coarse_normals,
                      std::span<const std::uint32_t> collapsed_into, const Mesh& mesh, std::span<const vec4> ambient) {
  // UVs are per (chart, vertex): from this cluster's LOD (fine or coarse).
  auto vertex = [&](const OrderedLod& lod, std::uint32_t local, std::span<const vec3> normals) {
    const std::uint32_t global = lod.vertices[local];
    const vec2 uv = lod.uvs.empty() ? vec2(0.0f) : lod.uvs[local];
    return PbVertex{mesh.positions[global], uv.x, normals[global], uv.y};
  };
  const std::size_t count = fine.vertices.size();
  out.fine.resize(count);
  out.coarse.resize(count);
  out.parent.resize(count);
  out.indices = fine.indices;
  out.acmr = fine.acmr;
  out.atvr = fine.atvr;
  for (std::size_t j = 0; j < count; ++j) {
    const std::uint32_t global = fine.vertices[j];
    out.fine[j] = vertex(fine, std::uint32_t(j), fine_normals);
    if (!coarse) {
      out.coarse[j] = out.fine[j];
      out.parent[j] = std::uint32_t(j);
      continue;
    }
    const std::uint32_t parent = collapsed_into[global];
    // The simplifier keeps every vertex's parent in all the vertex's charts; a
    // missing one is a bug, marked so the build reports it instead of reading past.
    out.parent[j] = coarse->local_index(fine.charts[j], parent);
    out.coarse[j] = out.parent[j] == UINT32_MAX ? out.fine[j] : vertex(*coarse, out.parent[j], coarse_normals);
  }
  // A surviving vertex keeps its input attributes: its bent normal and AO are the input's.
  if (!ambient.empty()) {
    out.ambient.resize(count);
    out.ambient_coarse.resize(count);
    for (std::size_t j = 0; j < count; ++j) {
      const std::uint32_t global = fine.vertices[j];
      out.ambient[j] = ambient[global];
      out.ambient_coarse[j] = coarse && out.parent[j] != UINT32_MAX ? ambient[collapsed_into[global]] : ambient[global];
    }
  }
}

}  // namespace ictinus::pb_geometry::detail
