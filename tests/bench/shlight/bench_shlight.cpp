// shlight throughput: SH projection of environment maps (megapixels per second,
// per layout, one thread), sun extraction, and AO / bent-normal baking with Embree
// (rays per second, 1 and 2 threads) on the Stanford bunny scripts/setup.sh fetches (a
// procedural sphere when it is missing).
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/shlight/bake.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sun.hpp>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

using namespace ictinus;
using namespace ictinus::shlight;
namespace fs = std::filesystem;

namespace {

ImageF noise_map(EnvLayout layout, int height) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 4.0f);
  ImageF image(layout_aspect(layout) * height, height, 3);
  for (float& v : image.pixels) v = u(rng);
  return image;
}

void BM_Project(benchmark::State& state) {
  const auto layout = EnvLayout(state.range(0));
  const ImageF map = noise_map(layout, int(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(project_environment_unchecked(map, layout));
  const double pixels = double(map.width) * map.height;
  state.counters["MP"] = benchmark::Counter(pixels * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(to_string(layout)) + " " + std::to_string(map.width) + "x" + std::to_string(map.height));
}
BENCHMARK(BM_Project)
    ->Args({int(EnvLayout::kLatlong), 512})
    ->Args({int(EnvLayout::kAngular), 1024})
    ->Args({int(EnvLayout::kParaboloid), 1024})
    ->Args({int(EnvLayout::kCube), 256})
    ->Unit(benchmark::kMillisecond);

void BM_ExtractSun(benchmark::State& state) {
  const fs::path path = fs::path(ICTINUS_DATA_DIR) / "skies/sunrise.exr";
  auto sky = fs::exists(path) ? load_image_float(path) : Result<ImageF>(noise_map(EnvLayout::kLatlong, 512));
  if (!sky) {
    state.SkipWithError(sky.error().message.c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(extract_sun(*sky));
  state.counters["MP"] = benchmark::Counter(double(sky->width) * sky->height * 1e-6 * double(state.iterations()),
                                            benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExtractSun)->Unit(benchmark::kMillisecond);

Mesh bench_mesh() {
  const fs::path path = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
  if (fs::exists(path))
    if (auto mesh = load_mesh(path)) return std::move(*mesh);
  Mesh m;  // a UV sphere over a plane
  const int n = 128;
  for (int t = 0; t <= n; ++t)
    for (int s = 0; s <= n; ++s) {
      const float theta = kPi * t / n, phi = 2 * kPi * s / n;
      const vec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      m.positions.push_back(d);
      m.normals.push_back(d);
    }
  for (int t = 0; t < n; ++t)
    for (int s = 0; s < n; ++s) {
      const std::uint32_t a = t * (n + 1) + s, c = a + n + 1;
      m.indices.insert(m.indices.end(), {a, a + 1, c, a + 1, c + 1, c});
    }
  return m;
}

void BM_BakeAo(benchmark::State& state) {
  static const Mesh mesh = bench_mesh();
  AoBakeOptions options;
  options.rays_per_vertex = 64;
  options.threads = int(state.range(0));
  std::uint64_t rays = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    auto bake = bake_ambient_occlusion(mesh, options);
    if (!bake) {
      state.SkipWithError(bake.error().message.c_str());
      return;
    }
    rays += bake->rays;
    seconds += bake->seconds;
  }
  // Rays per second of the ray casting (the BVH build is excluded: bake->seconds).
  state.counters["Mrays/s"] = double(rays) * 1e-6 / seconds;
  state.counters["vertices"] = double(mesh.vertex_count());
}
BENCHMARK(BM_BakeAo)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
