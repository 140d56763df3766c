// bench_scene: generation time and peak memory of the procedural Parthenon at a
// triangle budget, and optionally the progressive-buffer preprocess of the result
// (the goal for the 15M scene: <= 15 minutes and <= 8 GB on 2 cores).
//
//   build-scene/bin/bench_scene [TRIANGLES] [--preprocess] [--lods N]
//
// One configuration per process, because the peak resident set (getrusage
// ru_maxrss) is the process's: run it once per budget. Prints one JSON line.
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/scene/parthenon.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <sys/resource.h>

namespace {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ictinus;
  std::size_t triangles = 1'000'000;
  bool preprocess = false;
  int lods = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--preprocess")
      preprocess = true;
    else if (arg == "--lods" && i + 1 < argc)
      lods = std::atoi(argv[++i]);
    else if (arg.find_first_not_of("0123456789") == std::string::npos)
      triangles = std::stoull(arg);
    else {
      std::fprintf(stderr,
                   "bench_scene: unknown argument '%s' (usage: bench_scene [TRIANGLES] [--preprocess] [--lods N])\n",
                   arg.c_str());
      return 1;
    }
  }
  scene::ParthenonOptions options;
  options.triangles = triangles;
  scene::ParthenonReport report;
  const auto start = std::chrono::steady_clock::now();
  auto mesh = scene::generate_parthenon(options, Reporter::stderr_reporter(LogLevel::kWarning, true), &report);
  const double generate_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!mesh) {
    std::fprintf(stderr, "bench_scene: %s\n", mesh.error().message.c_str());
    return 1;
  }
  const double generate_peak = peak_rss_mb();
  std::printf(
      "{\"triangles\": %zu, \"vertices\": %zu, \"parts\": %zu, \"generate_s\": %.2f, \"generate_peak_mb\": %.0f",
      mesh->triangle_count(), mesh->vertex_count(), report.parts.size(), generate_seconds, generate_peak);
  if (preprocess) {
    pb_geometry::BuildOptions build;
    build.lod_count = lods;
    pb_geometry::BuildReport built;
    auto pm =
        pb_geometry::build_progressive_mesh(*mesh, build, Reporter::stderr_reporter(LogLevel::kWarning, true), &built);
    if (!pm) {
      std::fprintf(stderr, "\nbench_scene: preprocess: %s\n", pm.error().message.c_str());
      return 1;
    }
    std::printf(
        ", \"lods\": %d, \"clusters\": %zu, \"preprocess_s\": %.1f, \"clustering_s\": %.1f, "
        "\"simplification_s\": %.1f, \"buffers_s\": %.1f, \"peak_mb\": %.0f",
        lods, built.clusters.size(), built.total_seconds, built.clustering_seconds, built.simplification_seconds,
        built.buffer_seconds, peak_rss_mb());
  }
  std::printf("}\n");
  return 0;
}
