// Preprocess cost of pb_texture, in seconds per million input triangles, one
// thread, on the DATA.md meshes:
//   parametrization  build_charts on pb_geometry's LOD 0 clustering: disk
//                    splitting, corners, Tutte solves and the L2 stretch passes;
//   tutte_only       the same with stretch_passes = 0 (what the optimizer costs is the difference);
//   baking           bake_textures with default options: texture sizes (the
//                    per-cluster "packing"), rasterization, dilation, mips.
//
//   cmake -S . -B build-rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DICTINUS_BUILD_BENCHMARKS=ON
//   cmake --build build-rel --target bench_pb_texture && ./build-rel/bin/bench_pb_texture
#include <ictinus/core/mesh.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace {

using namespace ictinus;

struct Input {
  Mesh mesh;
  std::vector<std::uint32_t> clustering;
  std::uint32_t clusters = 0;
  pb_texture::ChartSet charts;
};

// pb_geometry's own LOD 0 clustering, caught through the provider hook.
const Input* input(const std::string& name) {
  static std::map<std::string, Input> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  auto mesh = load_mesh(std::filesystem::path(ICTINUS_DATA_DIR) / "meshes" / name);
  if (!mesh) return nullptr;
  Input in;
  in.mesh = std::move(*mesh);
  pb_geometry::BuildOptions options;
  options.lod_count = 1;
  options.threads = 1;
  options.chart_uvs = [&](const Mesh& m, std::span<const std::uint32_t> ids,
                          std::uint32_t count) -> Result<pb_geometry::ChartUvs> {
    in.clustering.assign(ids.begin(), ids.end());
    in.clusters = count;
    pb_texture::ChartOptions chart_options;
    chart_options.threads = 1;
    auto charts = pb_texture::build_charts(m, ids, count, chart_options);
    if (!charts) return charts.error();
    in.charts = std::move(*charts);
    return pb_texture::to_chart_uvs(m, in.charts);
  };
  if (!pb_geometry::build_progressive_mesh(in.mesh, options)) return nullptr;
  return &(cache[name] = std::move(in));
}

void per_million_triangles(benchmark::State& state, const Input& in) {
  state.counters["s_per_Mtri"] =
      benchmark::Counter(double(in.mesh.triangle_count()) * 1e-6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void parametrization(benchmark::State& state, const std::string& name, int passes) {
  const Input* in = input(name);
  if (!in) return state.SkipWithError((name + ": missing, run scripts/setup.sh").c_str());
  pb_texture::ChartOptions options;
  options.threads = 1;
  options.stretch_passes = passes;
  double before = 0.0, after = 0.0;
  for (auto _ : state) {
    auto charts = pb_texture::build_charts(in->mesh, in->clustering, in->clusters, options);
    if (!charts) return state.SkipWithError(charts.error().message.c_str());
    before = after = 0.0;
    for (const pb_texture::Chart& c : charts->charts) before += c.stretch_initial, after += c.stretch;
    benchmark::DoNotOptimize(charts);
  }
  per_million_triangles(state, *in);
  state.counters["charts"] = double(in->charts.charts.size());
  state.counters["stretch_after_over_before"] = before > 0.0 ? after / before : 1.0;
}

void baking(benchmark::State& state, const std::string& name) {
  const Input* in = input(name);
  if (!in) return state.SkipWithError((name + ": missing, run scripts/setup.sh").c_str());
  pb_texture::BakeOptions options;
  options.threads = 1;
  double efficiency = 0.0, texels = 0.0;
  for (auto _ : state) {
    auto textures = pb_texture::bake_textures(in->mesh, in->charts, options);
    if (!textures) return state.SkipWithError(textures.error().message.c_str());
    efficiency = textures->efficiency();
    texels = double(textures->texels(0));
    benchmark::DoNotOptimize(textures);
  }
  per_million_triangles(state, *in);
  state.counters["efficiency"] = efficiency;
  state.counters["lod0_Mtexels"] = texels * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string name : {"bunny00.off", "refined_elephant.off", "fandisk_large.off"}) {
    benchmark::RegisterBenchmark(("parametrization/" + name).c_str(), [name](benchmark::State& s) {
      parametrization(s, name, pb_texture::ChartOptions{}.stretch_passes);
    })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("tutte_only/" + name).c_str(), [name](benchmark::State& s) {
      parametrization(s, name, 0);
    })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("baking/" + name).c_str(), [name](benchmark::State& s) {
      baking(s, name);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
