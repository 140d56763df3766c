// build_progressive_mesh: the stages of build.hpp in order. LOD i's buffers need
// LOD i+1's vertex order (parents index into it), so the loop keeps two levels:
// simplify to i+1, order i+1's clusters, then fill i's buffers.
#include <ictinus/core/memory.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include "stages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <string>

namespace ictinus::pb_geometry {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Result<void> check_options(const BuildOptions& options) {
  if (options.lod_count < 1 || options.lod_count > 16)
    return make_error("options", "lod_count " + std::to_string(options.lod_count) + " is outside [1, 16]");
  if (!(options.max_cluster_radius >= 0.0f) || !std::isfinite(options.max_cluster_radius))
    return make_error(
        "options", "max_cluster_radius " + std::to_string(options.max_cluster_radius) + " is not a finite radius >= 0");
  if (options.cluster_triangles < 16)
    return make_error("options", "cluster_triangles " + std::to_string(options.cluster_triangles) + " is below 16");
  if (options.threads < 0) return make_error("options", "threads " + std::to_string(options.threads) + " is negative");
  return {};
}

// A provider's answer must fit the mesh: sizes, ids, finite UVs, one UV per (chart, vertex).
Result<void> check_chart_uvs(const Mesh& mesh, const ChartUvs& charts) {
  const std::size_t triangles = mesh.triangle_count();
  if (charts.triangle_chart.size() != triangles)
    return make_error("chart uvs", std::to_string(charts.triangle_chart.size()) + " chart ids for " +
                                       std::to_string(triangles) + " triangles");
  if (charts.corner_uvs.size() != 3 * triangles)
    return make_error("chart uvs", std::to_string(charts.corner_uvs.size()) + " corner UVs for " +
                                       std::to_string(triangles) + " triangles (3 each)");
  std::vector<std::uint8_t> used(charts.chart_count, 0);
  for (std::size_t t = 0; t < triangles; ++t) {
    if (charts.triangle_chart[t] >= charts.chart_count)
      return make_error("chart uvs", "triangle " + std::to_string(t) + " has chart " +
                                         std::to_string(charts.triangle_chart[t]) + " of " +
                                         std::to_string(charts.chart_count));
    used[charts.triangle_chart[t]] = 1;
  }
  for (std::uint32_t c = 0; c < charts.chart_count; ++c)
    if (!used[c]) return make_error("chart uvs", "chart " + std::to_string(c) + " has no triangles");
  if (!charts.chart_cluster.empty()) {
    if (charts.chart_cluster.size() != charts.chart_count)
      return make_error("chart uvs", std::to_string(charts.chart_cluster.size()) + " chart clusters for " +
                                         std::to_string(charts.chart_count) + " charts");
    const std::uint32_t clusters = *std::max_element(charts.chart_cluster.begin(), charts.chart_cluster.end()) + 1;
    std::vector<std::uint8_t> drawn(clusters, 0);
    for (std::uint32_t c : charts.chart_cluster) drawn[c] = 1;
    for (std::uint32_t c = 0; c < clusters; ++c)
      if (!drawn[c]) return make_error("chart uvs", "cluster " + std::to_string(c) + " has no chart");
  }
  // (chart, vertex) -> UV, through a sort of the corners.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> corners(3 * triangles);
  for (std::size_t i = 0; i < 3 * triangles; ++i) {
    const vec2 uv = charts.corner_uvs[i];
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
      return make_error("chart uvs", "corner " + std::to_string(i % 3) + " of triangle " + std::to_string(i / 3) +
                                         " has a UV that is not finite");
    corners[i] = {(std::uint64_t(charts.triangle_chart[i / 3]) << 32) | mesh.indices[i], std::uint32_t(i)};
  }
  std::sort(corners.begin(), corners.end());
  for (std::size_t i = 1; i < corners.size(); ++i)
    if (corners[i].first == corners[i - 1].first &&
        charts.corner_uvs[corners[i].second] != charts.corner_uvs[corners[i - 1].second])
      return make_error("chart uvs", "vertex " + std::to_string(corners[i].first & 0xffffffffu) +
                                         " has two different UVs in chart " + std::to_string(corners[i].first >> 32));
  return {};
}

// Rotates every triangle so that at a buffer switch (t = 1 in LOD i, t = 0 in
// LOD i + 1) a face that survives lists its morphed corners in the same rotation as
// LOD i + 1 lists them, so the rasterizer interpolates the same triangle the same
// way, bit for bit. A total order per LOD: the coarsest LOD's by local index, LOD
// i's by (its parent's rank in LOD i + 1, local index); each triangle starts at its
// lowest-ranked corner. (Rotation changes no cache statistic.)
void rotate_for_switches(Cluster& cluster) {
  const std::size_t lods = cluster.lods.size();
  std::vector<std::uint32_t> rank, finer_rank;
  for (std::size_t i = lods; i-- > 0;) {
    ClusterLod& lod = cluster.lods[i];
    const std::size_t n = lod.fine.size();
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    if (i + 1 < lods) {
      auto key = [&](std::uint32_t x) {
        const std::uint32_t p = lod.parent[x];
        return std::pair<std::uint32_t, std::uint32_t>(p < rank.size() ? rank[p] : UINT32_MAX, x);
      };
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
    }
    finer_rank.assign(n, 0);
    for (std::size_t r = 0; r < n; ++r) finer_rank[order[r]] = std::uint32_t(r);
    for (std::size_t t = 0; t + 2 < lod.indices.size(); t += 3) {
      std::uint32_t* tri = &lod.indices[t];
      const std::uint32_t a = finer_rank[tri[0]], b = finer_rank[tri[1]], c = finer_rank[tri[2]];
      const int first = a <= b && a <= c ? 0 : (b <= c ? 1 : 2);
      std::rotate(tri, tri + first, tri + 3);
    }
    rank.swap(finer_rank);
  }
}

Sphere bounds_of_all_lods(const Cluster& cluster) {
  Aabb box;
  for (const ClusterLod& lod : cluster.lods)
    for (const PbVertex& v : lod.fine) box.expand(v.position);
  if (box.empty()) return {};
  Sphere sphere{box.center(), 0.0f};
  for (const ClusterLod& lod : cluster.lods)
    for (const PbVertex& v : lod.fine) sphere.radius = std::max(sphere.radius, glm::length(v.position - sphere.center));
  return sphere;
}

}  // namespace

Result<ProgressiveMesh> build_progressive_mesh(const Mesh& mesh, const BuildOptions& options, const Reporter& reporter,
                                               BuildReport* report) {
  const Clock::time_point start = Clock::now();
  if (auto ok = check_options(options); !ok) return ok.error();
  if (auto ok = validate_mesh(mesh, "mesh"); !ok) return ok.error();
  if (mesh.triangle_count() == 0) return make_error("mesh", "no triangles");
  if (!options.vertex_ambient.empty() && options.vertex_ambient.size() != mesh.positions.size())
    return make_error("vertex ambient", std::to_string(options.vertex_ambient.size()) + " values for " +
                                            std::to_string(mesh.positions.size()) + " vertices");
  for (const vec4& a : options.vertex_ambient)
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z) || !std::isfinite(a.w))
      return make_error("vertex ambient", "not finite");
  for (std::uint32_t v : options.locked_vertices)
    if (v >= mesh.vertex_count())
      return make_error("locked vertices",
                        "vertex " + std::to_string(v) + " of " + std::to_string(mesh.vertex_count()));
  for (const ScheduledCollapse& c : options.scheduled_collapses)
    if (c.vertex >= mesh.vertex_count() || c.into >= mesh.vertex_count() || c.level < 0)
      return make_error("scheduled collapses", "vertex " + std::to_string(c.vertex) + " into " +
                                                   std::to_string(c.into) + " at level " + std::to_string(c.level) +
                                                   ": out of range (" + std::to_string(mesh.vertex_count()) +
                                                   " vertices)");
  const int threads = worker_threads(options.threads);
  const int lod_count = options.lod_count;

  reporter.report("clustering", 0.0f);
  detail::Clustering clustering =
      detail::cluster_triangles(mesh, std::size_t(options.cluster_triangles), options.max_cluster_radius);
  reporter.report("clustering", 1.0f);
  const double clustering_seconds = seconds_since(start);

  Clock::time_point stage = Clock::now();
  std::vector<vec2> corner_uvs;
  std::vector<std::uint32_t> pinned;
  // The simplifier's units are the charts (without chart UVs: the clusters);
  // chart_cluster groups them into the clusters that get buffers.
  std::vector<std::uint32_t> chart_cluster;
  double chart_seconds = 0.0;
  if (options.chart_uvs) {
    auto charts = options.chart_uvs(mesh, clustering.triangle_cluster, clustering.cluster_count);
    if (!charts) return charts.error();
    if (auto ok = check_chart_uvs(mesh, *charts); !ok) return ok.error();
    clustering.triangle_cluster = std::move(charts->triangle_chart);
    clustering.cluster_count = charts->chart_count;
    chart_cluster = std::move(charts->chart_cluster);
    corner_uvs = std::move(charts->corner_uvs);
    pinned = std::move(charts->pinned);
    chart_seconds = seconds_since(stage);
    stage = Clock::now();
  }
  const bool has_uvs = !corner_uvs.empty() || !mesh.uvs.empty();
  auto simplifier = detail::Simplifier::create(mesh, clustering, std::move(corner_uvs), pinned, options.locked_vertices,
                                               options.scheduled_collapses);
  if (!simplifier) return simplifier.error();
  detail::Level level = (*simplifier)->current_level();
  double simplification_seconds = seconds_since(stage), buffer_seconds = 0.0;

  // Per cluster, its charts (one each without chart_cluster).
  std::vector<std::vector<std::uint32_t>> cluster_charts;
  if (chart_cluster.empty()) {
    cluster_charts.resize(clustering.cluster_count);
    for (std::uint32_t c = 0; c < clustering.cluster_count; ++c) cluster_charts[c] = {c};
  } else {
    cluster_charts.resize(*std::max_element(chart_cluster.begin(), chart_cluster.end()) + 1);
    for (std::uint32_t c = 0; c < clustering.cluster_count; ++c) cluster_charts[chart_cluster[c]].push_back(c);
  }
  const std::size_t cluster_count = cluster_charts.size();
  auto order_level = [&](const detail::Level& l) {
    std::vector<detail::OrderedLod> ordered(cluster_count);
    const bool uvs = !l.cluster_corner_uvs.empty();
    parallel_for(cluster_count, threads, [&](std::size_t c) {
      // The cluster's charts one after another, each triangle with its chart.
      std::vector<std::uint32_t> triangles, triangle_charts;
      std::vector<vec2> uv;
      for (std::uint32_t chart : cluster_charts[c]) {
        const std::vector<std::uint32_t>& t = l.cluster_triangles[chart];
        triangles.insert(triangles.end(), t.begin(), t.end());
        triangle_charts.insert(triangle_charts.end(), t.size() / 3, chart);
        if (uvs) uv.insert(uv.end(), l.cluster_corner_uvs[chart].begin(), l.cluster_corner_uvs[chart].end());
      }
      ordered[c] = detail::order_cluster_lod(triangles, triangle_charts, uv);
    });
    return ordered;
  };
  stage = Clock::now();
  std::vector<detail::OrderedLod> ordered = order_level(level);
  buffer_seconds += seconds_since(stage);

  ProgressiveMesh result;
  result.lod_count = lod_count;
  result.has_uvs = has_uvs;
  result.bounds = mesh.bounds();
  result.clusters.resize(cluster_count);
  for (Cluster& cluster : result.clusters) cluster.lods.resize(std::size_t(lod_count));

  for (int i = 0; i < lod_count; ++i) {
    const bool coarsest = i + 1 == lod_count;
    detail::Level next;
    std::vector<detail::OrderedLod> next_ordered;
    std::vector<std::uint32_t> parent;
    if (!coarsest) {
      stage = Clock::now();
      parent = (*simplifier)->simplify_level(reporter, i, lod_count - 1);
      next = (*simplifier)->current_level();
      simplification_seconds += seconds_since(stage);
      stage = Clock::now();
      next_ordered = order_level(next);
      buffer_seconds += seconds_since(stage);
    }
    stage = Clock::now();
    reporter.report("buffers", float(i) / float(lod_count));
    parallel_for(cluster_count, threads, [&](std::size_t c) {
      detail::fill_cluster_lod(result.clusters[c].lods[std::size_t(i)], ordered[c], level.normals,
                               coarsest ? nullptr : &next_ordered[c], next.normals, parent, mesh,
                               options.vertex_ambient);
    });
    buffer_seconds += seconds_since(stage);
    level = std::move(next);
    ordered = std::move(next_ordered);
  }
  reporter.report("simplifying", 1.0f);
  reporter.report("buffers", 1.0f);

  for (std::size_t c = 0; c < cluster_count; ++c) {
    Cluster& cluster = result.clusters[c];
    for (std::size_t i = 0; i + 1 < cluster.lods.size(); ++i)
      for (std::uint32_t p : cluster.lods[i].parent)
        if (p >= cluster.lods[i + 1].fine.size())
          return make_error("mesh", "internal error: cluster " + std::to_string(c) + " LOD " + std::to_string(i) +
                                        " has a vertex whose parent left the cluster");
    rotate_for_switches(cluster);
    cluster.bounds = bounds_of_all_lods(cluster);
    result.max_cluster_radius = std::max(result.max_cluster_radius, cluster.bounds.radius);
  }

  if (report) {
    *report = BuildReport{};
    report->input_vertices = mesh.vertex_count();
    report->input_triangles = mesh.triangle_count();
    for (std::size_t c = 0; c < cluster_count; ++c) {
      BuildReport::Cluster& rc = report->clusters.emplace_back();
      rc.id = std::uint32_t(c);
      rc.radius = result.clusters[c].bounds.radius;
      for (const ClusterLod& lod : result.clusters[c].lods)
        rc.lods.push_back({lod.fine.size(), lod.indices.size() / 3, lod.acmr, lod.atvr});
    }
    report->clustering_seconds = clustering_seconds;
    report->chart_seconds = chart_seconds;
    report->simplification_seconds = simplification_seconds;
    report->buffer_seconds = buffer_seconds;
    report->total_seconds = seconds_since(start);
    report->peak_memory_bytes = std::size_t(peak_resident_bytes());
    report->refused_collapses = (*simplifier)->refused_collapses();
    // A collapse scheduled past the last step is not made either.
    for (const ScheduledCollapse& c : options.scheduled_collapses)
      if (c.level >= lod_count - 1) report->refused_collapses.push_back(c.vertex);
  }
  return result;
}

}  // namespace ictinus::pb_geometry
