// Preprocess cost of pb_texture, in seconds per million input triangles, one
// thread, on the DATA.md meshes:
//   parametrization  build_charts on pb_geometry's LOD 0 clustering: disk
//                    splitting, corners, Tutte solves and the L2 stretch passes;
//   tutte_only       the same with stretch_passes = 0 (what the optimizer costs is the difference);
//   baking           bake_textures with default options: texture sizes (the
//                    per-cluster texture sizes), rasterization, dilation, mips;
//   packing          tetris_pack of every chart's LOD 0 texels (bilinear_footprint
//                    of its triangles at its baked texture size, gutter included)
//                    into one square atlas, rotations on: efficiency and atlas side;
//   packing_uniform  the same with every chart at one texel density (free sizes);
//   coarse_atlas     build_coarse_atlas on the default progressive mesh of the
//                    mesh with its baked textures: the CBH atlas of the coarsest mips.
//
//   cmake -S . -B build-rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DICTINUS_BUILD_BENCHMARKS=ON
//   cmake --build build-rel --target bench_pb_texture && ./build-rel/bin/bench_pb_texture
#include <ictinus/core/mesh.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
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

// The baked textures of `in` (default options, one thread), cached.
const pb_texture::TextureSet* baked(const std::string& name, const Input& in) {
  static std::map<std::string, pb_texture::TextureSet> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  pb_texture::BakeOptions options;
  options.threads = 1;
  auto textures = pb_texture::bake_textures(in.mesh, in.charts, options);
  if (!textures) return nullptr;
  return &(cache[name] = std::move(*textures));
}

// uniform = false: each chart at its baked (power-of-two) texture size; true: every
// chart at one texel density, the baking budget spread by 3D area (side = the
// chart's texels / its UV area, rounded), as an atlas of free-size charts would be.
void packing(benchmark::State& state, const std::string& name, bool uniform) {
  const Input* in = input(name);
  if (!in) return state.SkipWithError((name + ": missing, run scripts/setup.sh").c_str());
  const pb_texture::TextureSet* textures = baked(name, *in);
  if (!textures) return state.SkipWithError("baking failed");
  std::vector<pb_texture::ChartMask> masks;
  std::vector<vec2> uvs;
  double total_area = 0.0;
  for (const pb_texture::Chart& chart : in->charts.charts) total_area += chart.area;
  const double budget = double(pb_texture::BakeOptions{}.texel_budget);
  for (std::size_t c = 0; c < in->charts.charts.size(); ++c) {
    const pb_texture::Chart& chart = in->charts.charts[c];
    uvs.clear();
    double uv_area = 0.0;
    for (std::uint32_t t : chart.triangles) {
      for (int k = 0; k < 3; ++k) uvs.push_back(chart.uv_of(in->mesh.indices[3 * std::size_t(t) + std::size_t(k)]));
      const vec2 a = uvs[uvs.size() - 3], b = uvs[uvs.size() - 2], d = uvs[uvs.size() - 1];
      uv_area += 0.5 * std::abs(double((b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x)));
    }
    const int side =
        uniform ? std::max(2, int(std::lround(std::sqrt(budget * chart.area / total_area / std::max(uv_area, 1e-9)))))
                : textures->clusters[c].size;
    masks.push_back(pb_texture::bilinear_footprint(uvs, side));
  }
  double efficiency = 0.0, side = 0.0, tried = 0.0;
  for (auto _ : state) {
    auto packed = pb_texture::tetris_pack(masks);
    if (!packed) return state.SkipWithError(packed.error().message.c_str());
    efficiency = packed->efficiency();
    side = double(packed->size);
    tried = double(packed->sizes_tried);
    benchmark::DoNotOptimize(packed);
  }
  per_million_triangles(state, *in);
  state.counters["charts"] = double(masks.size());
  state.counters["efficiency"] = efficiency;
  state.counters["atlas_side"] = side;
  state.counters["sizes_tried"] = tried;
}

void coarse_atlas(benchmark::State& state, const std::string& name) {
  static std::map<std::string, std::pair<pb_geometry::ProgressiveMesh, pb_texture::TextureSet>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto mesh = load_mesh(std::filesystem::path(ICTINUS_DATA_DIR) / "meshes" / name);
    if (!mesh) return state.SkipWithError((name + ": missing, run scripts/setup.sh").c_str());
    auto charts = std::make_shared<pb_texture::ChartSet>();
    pb_geometry::BuildOptions build;
    build.chart_uvs = pb_texture::chart_uv_provider(charts);
    auto pm = pb_geometry::build_progressive_mesh(*mesh, build);
    if (!pm) return state.SkipWithError(pm.error().message.c_str());
    pb_texture::BakeOptions bake;
    bake.lod_count = pm->lod_count;
    auto textures = pb_texture::bake_textures(*mesh, *charts, bake);
    if (!textures) return state.SkipWithError(textures.error().message.c_str());
    it = cache.emplace(name, std::pair{std::move(*pm), std::move(*textures)}).first;
  }
  double efficiency = 0.0, side = 0.0;
  for (auto _ : state) {
    auto atlas = pb_texture::build_coarse_atlas(it->second.first, it->second.second);
    if (!atlas) return state.SkipWithError(atlas.error().message.c_str());
    efficiency = atlas->efficiency;
    side = double(atlas->size);
    benchmark::DoNotOptimize(atlas);
  }
  state.counters["clusters"] = double(it->second.first.clusters.size());
  state.counters["efficiency"] = efficiency;
  state.counters["atlas_side"] = side;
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
    benchmark::RegisterBenchmark(("packing/" + name).c_str(), [name](benchmark::State& s) {
      packing(s, name, false);
    })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("packing_uniform/" + name).c_str(), [name](benchmark::State& s) {
      packing(s, name, true);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("coarse_atlas/bunny00.off", [](benchmark::State& s) {
    coarse_atlas(s, "bunny00.off");
  })->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
