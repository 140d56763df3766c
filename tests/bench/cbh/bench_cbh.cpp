// CBH benchmarks: the greedy tree's build time for 10k and 100k clusters, the
// cut's cost, and the draw calls per frame with and without the CBH along a
// camera receding from the scene (printed as a table after the timings).
//
//   build-bench/bin/bench_cbh
//
// The scene is a field of clusters like a large scan split into pieces: cluster
// spheres of radius ~1 on a jittered grid over a gently rolling terrain.
#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/camera.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace ictinus;

namespace {

std::vector<Sphere> cluster_field(std::size_t count) {
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(double(count))));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> jitter(-0.4f, 0.4f), radius(0.8f, 1.2f);
  std::vector<Sphere> out;
  out.reserve(count);
  for (std::size_t i = 0; out.size() < count; ++i) {
    const float x = 1.6f * (float(i % side) - 0.5f * float(side)) + jitter(rng);
    const float z = 1.6f * (float(i / side) - 0.5f * float(side)) + jitter(rng);
    out.push_back({{x, 3.0f * std::sin(0.05f * x) * std::cos(0.04f * z) + jitter(rng), z}, radius(rng)});
  }
  return out;
}

void BM_BuildHierarchy(benchmark::State& state) {
  const auto spheres = cluster_field(static_cast<std::size_t>(state.range(0)));
  const std::vector<std::uint32_t> counts(spheres.size(), 3 * 128);
  for (auto _ : state) benchmark::DoNotOptimize(cbh::build_hierarchy(spheres, counts));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_BuildHierarchy)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);

// The default LOD bands for these clusters: the tightest k the no-pop constraint allows.
LodBands bands_for(float max_radius) { return {.k = LodBands::min_k(max_radius, 0.5f), .s = 0.5f, .lod_count = 5}; }

Camera receding_camera(float distance, float scene_radius) {
  Camera camera;
  camera.target = {0, 0, 0};
  camera.eye = glm::normalize(vec3(0.3f, 0.35f, 1.0f)) * distance;
  camera.fit_depth_range(Sphere{{0, 0, 0}, scene_radius});
  return camera;
}

void BM_SelectCut(benchmark::State& state) {
  const auto spheres = cluster_field(100'000);
  const std::vector<std::uint32_t> counts(spheres.size(), 3 * 128);
  const cbh::Hierarchy h = cbh::build_hierarchy(spheres, counts);
  const float scene_radius = h.nodes[static_cast<std::size_t>(h.root)].bounds.radius;
  const Camera camera = receding_camera(scene_radius * static_cast<float>(state.range(0)) / 4.0f, scene_radius);
  cbh::Cut cut;
  cut.reserve(h);
  for (auto _ : state) cbh::select_cut(h, camera.frustum(), bands_for(1.2f), camera.eye, cut);
  state.counters["draws"] = double(cut.ranges.size() + cut.fine_clusters.size());
}
BENCHMARK(BM_SelectCut)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMicrosecond);

// Draw calls per frame along a camera receding from the scene's centre to far
// away, with the CBH (its ranges + the finer clusters) and without (one draw per
// visible cluster, the coarsest ones included).
void receding_table(std::size_t count) {
  const auto spheres = cluster_field(count);
  const std::vector<std::uint32_t> counts(spheres.size(), 3 * 128);
  const cbh::Hierarchy h = cbh::build_hierarchy(spheres, counts);
  const float scene_radius = h.nodes[static_cast<std::size_t>(h.root)].bounds.radius;
  const LodBands bands = bands_for(1.2f);
  cbh::Cut cut;
  cut.reserve(h);
  std::printf("\n%zu clusters, scene radius %.0f, coarsest LOD from %.1f\n", count, double(scene_radius),
              double(bands.band_start(bands.lod_count - 1)));
  std::printf("%10s %10s %12s %10s %10s %8s\n", "distance", "visible", "no-CBH draws", "CBH draws", "via CBH",
              "% of n");
  for (float f : {0.05f, 0.25f, 0.5f, 1.0f, 2.0f, 4.0f, 8.0f, 16.0f}) {
    const Camera camera = receding_camera(scene_radius * f, scene_radius);
    const Frustum frustum = camera.frustum();
    cbh::select_cut(h, frustum, bands, camera.eye, cut);
    std::size_t visible = 0;
    for (const Sphere& s : spheres) visible += frustum.visible(s);
    const std::size_t draws = cut.ranges.size() + cut.fine_clusters.size();
    std::printf("%10.0f %10zu %12zu %10zu %10u %7.2f%%\n", double(scene_radius * f), visible, visible, draws,
                cut.coarse_clusters, 100.0 * double(draws) / double(count));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  receding_table(10'000);
  receding_table(100'000);
  return 0;
}
