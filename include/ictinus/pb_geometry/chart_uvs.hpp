// ictinus/pb_geometry/chart_uvs.hpp: how a texture preprocess hands its charts
// to the progressive-buffer build (BuildOptions::chart_uvs): plain data and a
// callback type. Runtime header (core only).
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace ictinus::pb_geometry {

// Texture-chart UVs for the LOD 0 clusters, given by a texture preprocess (e.g.
// ictinus::pb_texture::chart_uv_provider) through BuildOptions::chart_uvs. A chart
// is a piece of one cluster with its own UVs; a cluster holds one chart or several
// (chart_cluster), all in the cluster's one texture. A vertex on a chart boundary
// (a cluster boundary, or a seam between two charts of one cluster) has one UV per
// chart: in the buffers it is one vertex per chart. The simplifier treats every
// chart boundary like a cluster boundary: simplified once for both sides, a
// boundary vertex only collapsing along it, each chart to 1/4 of its vertices.
struct ChartUvs {
  // The charts: one id per triangle in [0, chart_count). The provider may refine
  // the clustering it was given (split a cluster that is not a topological disk);
  // every id must have at least one triangle.
  std::vector<std::uint32_t> triangle_chart;
  std::uint32_t chart_count = 0;
  // Per chart: the cluster it is drawn in, ids in [0, N) each with at least one
  // chart. Empty: every chart is a cluster of its own (N = chart_count).
  std::vector<std::uint32_t> chart_cluster;
  // 3 per triangle: the UV of each triangle corner in its chart. All corners of one
  // vertex in one chart must be equal (one UV per (chart, vertex)).
  std::vector<vec2> corner_uvs;
  // Vertices that never collapse: the chart outline's corners. Every other chart
  // boundary vertex must lie on a straight segment between two of them in each of
  // its charts, so a boundary collapse along its boundary keeps the outline.
  std::vector<std::uint32_t> pinned;
};

// Called once per build with the input mesh and its LOD 0 clustering.
using ChartUvProvider = std::function<Result<ChartUvs>(
    const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster, std::uint32_t cluster_count)>;

}  // namespace ictinus::pb_geometry
