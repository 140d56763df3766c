// build_progressive_mesh: the stages of build.hpp in order. LOD i's buffers need
// LOD i+1's vertex order (parents index into it), so the loop keeps two levels:
// simplify to i+1, order i+1's clusters, then fill i's buffers.
#include <ictinus/pb_geometry/build.hpp>

#include "stages.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace ictinus::pb_geometry {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// VmHWM of /proc/self/status: the process's peak resident set.
std::size_t peak_memory_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::size_t(std::strtoull(line.c_str() + 6, nullptr, 10)) * 1024;
  return 0;
}

Result<void> check_options(const BuildOptions& options) {
  if (options.lod_count < 1 || options.lod_count > 16)
    return make_error("options", "lod_count " + std::to_string(options.lod_count) + " is outside [1, 16]");
  if (options.cluster_triangles < 16)
    return make_error("options", "cluster_triangles " + std::to_string(options.cluster_triangles) + " is below 16");
  if (options.threads < 0) return make_error("options", "threads " + std::to_string(options.threads) + " is negative");
  return {};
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
  const int threads = options.threads > 0 ? options.threads : std::max(1, int(std::thread::hardware_concurrency()));
  const int lod_count = options.lod_count;

  reporter.report("clustering", 0.0f);
  const detail::Clustering clustering = detail::cluster_triangles(mesh, std::size_t(options.cluster_triangles));
  reporter.report("clustering", 1.0f);
  const double clustering_seconds = seconds_since(start);

  Clock::time_point stage = Clock::now();
  auto simplifier = detail::Simplifier::create(mesh, clustering);
  if (!simplifier) return simplifier.error();
  detail::Level level = (*simplifier)->current_level();
  double simplification_seconds = seconds_since(stage), buffer_seconds = 0.0;

  const std::size_t cluster_count = clustering.cluster_count;
  auto order_level = [&](const detail::Level& l) {
    std::vector<detail::OrderedLod> ordered(cluster_count);
    detail::parallel_for(cluster_count, threads,
                         [&](std::size_t c) { ordered[c] = detail::order_cluster_lod(l.cluster_triangles[c]); });
    return ordered;
  };
  stage = Clock::now();
  std::vector<detail::OrderedLod> ordered = order_level(level);
  buffer_seconds += seconds_since(stage);

  ProgressiveMesh result;
  result.lod_count = lod_count;
  result.has_uvs = !mesh.uvs.empty();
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
    detail::parallel_for(cluster_count, threads, [&](std::size_t c) {
      detail::fill_cluster_lod(result.clusters[c].lods[std::size_t(i)], ordered[c], level.normals,
                               coarsest ? nullptr : &next_ordered[c], next.normals, parent, mesh);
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
    report->simplification_seconds = simplification_seconds;
    report->buffer_seconds = buffer_seconds;
    report->total_seconds = seconds_since(start);
    report->peak_memory_bytes = peak_memory_bytes();
  }
  return result;
}

}  // namespace ictinus::pb_geometry
