// Preprocess cost of pb_texture, in seconds per million input triangles, one
// thread, on the meshes scripts/setup.sh fetches:
//   parametrization  build_charts on pb_geometry's LOD 0 clustering, default
//                    options: disk splitting, corners, Tutte solves, the
//                    coarse-to-fine L2 stretch passes and stretch-bound splits;
//   parametrization_single, parametrization_hierarchical_N
//                    the optimizer alone (no stretch-bound splits): 8 sweeps over
//                    the chart, or N sweeps per level coarse-to-fine; counters:
//                    mean / area-weighted RMS / worst chart stretch, levels;
//   tutte_only       no stretch passes (what the optimizer costs is the difference);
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
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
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

void parametrization(benchmark::State& state, const std::string& name, int passes, bool hierarchical,
                     bool split = true) {
  const Input* in = input(name);
  if (!in) return state.SkipWithError((name + ": missing, run scripts/setup.sh").c_str());
  pb_texture::ChartOptions options;
  options.threads = 1;
  options.stretch_passes = passes;
  options.hierarchical = hierarchical;
  if (!split) options.max_split_rounds = 0;
  double before = 0.0, after = 0.0, weighted = 0.0, area = 0.0, worst = 0.0, levels = 0.0, flat = 0.0;
  std::size_t charts_out = 0;
  for (auto _ : state) {
    auto charts = pb_texture::build_charts(in->mesh, in->clustering, in->clusters, options);
    if (!charts) return state.SkipWithError(charts.error().message.c_str());
    before = after = weighted = area = worst = levels = flat = 0.0;
    for (const pb_texture::Chart& c : charts->charts) {
      before += c.stretch_initial, after += c.stretch;
      weighted += c.area * c.stretch * c.stretch, area += c.area;
      worst = std::max(worst, c.stretch);
      levels += c.levels;
      flat += c.levels == 1 && c.interior_vertices > 16;  // no hierarchy (fallback or single level)
    }
    charts_out = charts->charts.size();
    benchmark::DoNotOptimize(charts);
  }
  per_million_triangles(state, *in);
  state.counters["charts"] = double(charts_out);
  state.counters["stretch_after_over_before"] = before > 0.0 ? after / before : 1.0;
  // Per chart: the mean stretch, the area-weighted RMS (the whole surface's L2
  // stretch if every chart got texels by area) and the worst chart.
  state.counters["mean_stretch"] = charts_out ? after / double(charts_out) : 0.0;
  state.counters["rms_stretch"] = area > 0.0 ? std::sqrt(weighted / area) : 0.0;
  state.counters["max_stretch"] = worst;
  state.counters["mean_levels"] = charts_out ? levels / double(charts_out) : 0.0;
  state.counters["single_level_charts"] = flat;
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
  const double budget = double(pb_texture::TextureLayout{}.texel_budget);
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
  // Single-level (the whole chart, 8 passes) against coarse-to-fine (per level
  // 2, 4 or 8 passes) on every fetched test mesh, no stretch-bound splitting (the
  // optimizers alone): the stretch counters and the time. parametrization/ below
  // is the default (coarse-to-fine, 2 per level, splitting on).
  for (const std::string name :
       {"bunny00.off", "refined_elephant.off", "fandisk_large.off", "ChineseDragon-10kv.off", "lion-head.off"}) {
    benchmark::RegisterBenchmark(("parametrization_single/" + name).c_str(), [name](benchmark::State& s) {
      parametrization(s, name, 8, false, false);
    })->Unit(benchmark::kMillisecond);
    for (const int passes : {2, 4, 8})
      benchmark::RegisterBenchmark(
          ("parametrization_hierarchical_" + std::to_string(passes) + "/" + name).c_str(),
          [name, passes](benchmark::State& s) { parametrization(s, name, passes, true, false); })
          ->Unit(benchmark::kMillisecond);
  }
  for (const std::string name :
       {"bunny00.off", "refined_elephant.off", "fandisk_large.off", "ChineseDragon-10kv.off", "lion-head.off"})
    benchmark::RegisterBenchmark(("parametrization/" + name).c_str(), [name](benchmark::State& s) {
      parametrization(s, name, pb_texture::ChartOptions{}.stretch_passes, pb_texture::ChartOptions{}.hierarchical);
    })->Unit(benchmark::kMillisecond);
  for (const std::string name : {"bunny00.off", "refined_elephant.off", "fandisk_large.off"}) {
    benchmark::RegisterBenchmark(("tutte_only/" + name).c_str(), [name](benchmark::State& s) {
      parametrization(s, name, 0, false, false);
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
