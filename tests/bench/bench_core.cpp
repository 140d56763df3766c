// Per-cluster culling cost: the loop every module runs over thousands of
// clusters each frame. Reports spheres (or boxes) classified per second.
#include <ictinus/core/camera.hpp>

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

using namespace ictinus;

namespace {

template <typename Volume, typename Make>
void classify_all(benchmark::State& state, Make make) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(-50.0f, 50.0f), size(0.1f, 2.0f);
  std::vector<Volume> volumes(static_cast<std::size_t>(state.range(0)));
  for (Volume& v : volumes) v = make(vec3(pos(rng), pos(rng), pos(rng)), size(rng));
  Camera camera;
  camera.eye = {0, 0, 60};
  camera.z_far = 200.0f;
  const Frustum frustum = camera.frustum();
  for (auto _ : state) {
    std::size_t visible = 0;
    for (const Volume& v : volumes) visible += frustum.visible(v);
    benchmark::DoNotOptimize(visible);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_FrustumSpheres(benchmark::State& state) {
  classify_all<Sphere>(state, [](vec3 c, float r) { return Sphere{c, r}; });
}
void BM_FrustumBoxes(benchmark::State& state) {
  classify_all<Aabb>(state, [](vec3 c, float r) { return Aabb{c - r, c + r}; });
}

BENCHMARK(BM_FrustumSpheres)->Arg(1 << 12)->Arg(1 << 16);
BENCHMARK(BM_FrustumBoxes)->Arg(1 << 12)->Arg(1 << 16);

}  // namespace
