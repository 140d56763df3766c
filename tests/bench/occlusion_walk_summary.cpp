// occlusion_walk_summary FULL_STATS CULLED_STATS: the side-by-side of two
// occlusion_sample runs along the same path (--no-occlusion, then culled): mean
// triangles, clusters, CPU and GPU frame times over all frames and over the frames
// inside the colonnade (the sample's `inside_colonnade` field), their ratios, and
// the largest query_waits of any frame (must be 0).
#include <nlohmann/json.hpp>

#include "stats_file.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace {

struct Means {
  double triangles = 0, clusters = 0, cpu_ms = 0, gpu_ms = 0;
  int frames = 0, gpu_frames = 0;
};

Means means(const nlohmann::json& stats, bool inside_only) {
  Means m;
  for (const auto& f : stats["frames"]) {
    if (inside_only && !f.value("inside_colonnade", false)) continue;
    m.triangles += f["triangles"].get<double>();
    m.clusters += f["clusters_drawn"].get<double>();
    m.cpu_ms += f["cpu_ms"].get<double>();
    if (f["gpu_ms"].is_number()) {
      m.gpu_ms += f["gpu_ms"].get<double>();
      ++m.gpu_frames;
    }
    ++m.frames;
  }
  if (m.frames) m.triangles /= m.frames, m.clusters /= m.frames, m.cpu_ms /= m.frames;
  if (m.gpu_frames) m.gpu_ms /= m.gpu_frames;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: occlusion_walk_summary FULL_STATS CULLED_STATS\n");
    return 1;
  }
  nlohmann::json stats[2];
  for (int i = 0; i < 2; ++i) {
    auto read = ictinus::bench::read_stats(argv[1 + i]);
    if (!read) {
      std::fprintf(stderr, "occlusion_walk_summary: %s\n", read.error().message.c_str());
      return 1;
    }
    stats[i] = std::move(*read);
  }
  for (bool inside : {false, true}) {
    const Means full = means(stats[0], inside), culled = means(stats[1], inside);
    std::printf("%s (%d frames)\n", inside ? "inside the colonnade" : "whole walk", full.frames);
    std::printf("  %-18s %12s %12s %10s\n", "", "no culling", "culled", "ratio");
    auto row = [](const char* name, double a, double b) {
      std::printf("  %-18s %12.3f %12.3f %10.2f\n", name, a, b, b > 0 ? a / b : 0.0);
    };
    row("triangles", full.triangles, culled.triangles);
    row("clusters drawn", full.clusters, culled.clusters);
    row("cpu_ms", full.cpu_ms, culled.cpu_ms);
    row("gpu_ms", full.gpu_ms, culled.gpu_ms);
  }
  int waits = 0;
  for (const auto& f : stats[1]["frames"]) waits = std::max(waits, f["query_waits"].get<int>());
  std::printf("largest query_waits in a frame (culled): %d\n", waits);
  return waits == 0 ? 0 : 1;
}
