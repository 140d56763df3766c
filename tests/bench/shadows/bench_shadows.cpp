// GPU time of the shadow resolve pass per filter, in one run on one context:
// 1, 4 and 16 taps, and amortized 4 taps (reprojection cache, static camera,
// steady state). The talk's claim is that amortized 4-tap looks like 16-tap; the
// goal here is that it costs at most 0.4 of it. Prints the ratio at the end.
//
//   cmake -S . -B build-rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DICTINUS_BUILD_BENCHMARKS=ON
//   cmake --build build-rel --target bench_shadows && ./build-rel/bin/bench_shadows [--size WxH]
// Time is the GPU's (GL_TIMESTAMP queries around the pass), reported as manual time.
#include <ictinus/gl/context.hpp>
#include <ictinus/shadows/gl_shadows.hpp>

#include "../../../samples/shadows/scene.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

using namespace ictinus;
using namespace ictinus::shadows_sample;

namespace {

ivec2 g_size{1280, 720};
double g_paired_ratio = -1.0;
std::map<std::string, double> g_min_ms;  // fastest GPU ms by filter: "1", "4", "16", "amortized"

// The sample's default scene, camera and sun, drawn once into the G-buffer.
struct Fixture {
  std::unique_ptr<gl::Context> context;
  Geometry geometry;
  Shape ground, cube, column;
  std::vector<Object> objects;
  std::optional<GBuffer> gbuffer;
  gl::Program scene_program;
  Camera camera;
  shadows::LightFit fit;

  static Fixture& get() {
    static Fixture f = make();
    return f;
  }
  static Fixture make() {
    Fixture f;
    auto context = gl::Context::create({}, {});
    if (!context) {
      std::fprintf(stderr, "bench_shadows: %s\n", context.error().message.c_str());
      std::exit(1);
    }
    f.context = std::move(*context);
    f.ground = f.geometry.add_ground();
    f.cube = f.geometry.add_cube();
    f.column = f.geometry.add_cylinder(32);
    f.geometry.upload();
    f.objects.push_back({&f.ground, place({0, 0, 0}, {8, 1, 8}), vec3(0.55f), 1});
    for (int k = 0; k < 6; ++k)
      f.objects.push_back(
          {&f.column, place({-3.0f + 1.2f * float(k), 0, -1.0f}, {0.25f, 3.0f, 0.25f}), vec3(0.85f), 2 + k});
    f.objects.push_back({&f.cube, place({-3.4f, 3.0f, -1.35f}, {6.8f, 0.35f, 0.7f}), vec3(0.85f), 8});
    Aabb scene;
    for (const Object& o : f.objects) scene.expand(o.world_box());
    f.camera = Camera::framing(Sphere{vec3(0, 1.5f, 0), 4.5f}, glm::radians(45.0f), float(g_size.x) / float(g_size.y));
    auto fit = shadows::fit_sun_to_bounds(scene, shadows::sun_direction(30.0f, 320.0f), {.resolution = 2048});
    f.fit = *fit;
    auto gbuffer = GBuffer::create(g_size);
    f.gbuffer.emplace(std::move(*gbuffer));
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "shadows/gbuffer.vert"},
                                      {GL_FRAGMENT_SHADER, "shadows/gbuffer.frag"}};
    auto program = gl::Program::load(stages);
    if (!program) {
      std::fprintf(stderr, "bench_shadows: %s\n", program.error().message.c_str());
      std::exit(1);
    }
    f.scene_program = std::move(*program);
    f.gbuffer->begin();
    f.geometry.draw(f.scene_program, f.camera.view_projection(), f.objects);
    glFinish();
    return f;
  }
};

void resolve_pass(benchmark::State& state, const char* key, int taps, bool amortized) {
  Fixture& f = Fixture::get();
  auto renderer = shadows::GlShadows::create(g_size, 2048);
  if (!renderer) {
    state.SkipWithError(renderer.error().message.c_str());
    return;
  }
  (void)renderer->set_settings({.taps = taps, .amortized = amortized, .edge_blur = false});
  renderer->render_map(f.fit, [&](const mat4& vp) { f.geometry.draw(renderer->caster_program(), vp, f.objects); });
  const shadows::ResolveInput input{f.gbuffer->depth.id(), f.gbuffer->normal.id(), f.camera.view_projection()};
  for (int warm = 0; warm < 8; ++warm) renderer->resolve(input, f.fit);  // the cache at steady state
  const gl::Query begin = gl::Query::create(GL_TIMESTAMP), end = gl::Query::create(GL_TIMESTAMP);
  double total_ms = 0.0, min_ms = 1e30;
  for (auto _ : state) {
    glQueryCounter(begin.id(), GL_TIMESTAMP);
    renderer->resolve(input, f.fit);
    glQueryCounter(end.id(), GL_TIMESTAMP);
    const double ms = double(end.result() - begin.result()) * 1e-6;  // waits: fine in a benchmark
    state.SetIterationTime(ms * 1e-3);
    total_ms += ms;
    min_ms = std::min(min_ms, ms);
  }
  state.counters["gpu_ms"] = total_ms / double(state.iterations());
  // The fastest iteration: the least disturbed by other processes on a software
  // rasterizer sharing the CPU; the ratio below uses it.
  state.counters["gpu_ms_min"] = min_ms;
  g_min_ms[key] = min_ms;
}

// Two timestamps around nothing: the measurement's own floor on this driver.
void BM_TimerFloor(benchmark::State& state) {
  Fixture::get();
  const gl::Query begin = gl::Query::create(GL_TIMESTAMP), end = gl::Query::create(GL_TIMESTAMP);
  double total_ms = 0.0;
  for (auto _ : state) {
    glQueryCounter(begin.id(), GL_TIMESTAMP);
    glQueryCounter(end.id(), GL_TIMESTAMP);
    const double ms = double(end.result() - begin.result()) * 1e-6;
    state.SetIterationTime(ms * 1e-3);
    total_ms += ms;
  }
  state.counters["gpu_ms"] = total_ms / double(state.iterations());
}

// 16-tap and amortized 4-tap resolves in alternation, so that both see the same
// load (llvmpipe shares the CPU with whatever else runs): the ratio of their sums.
void BM_PairedAmortizedVs16Tap(benchmark::State& state) {
  Fixture& f = Fixture::get();
  auto sixteen = shadows::GlShadows::create(g_size, 2048);
  auto amortized = shadows::GlShadows::create(g_size, 2048);
  if (!sixteen || !amortized) {
    state.SkipWithError("cannot create the renderers");
    return;
  }
  (void)sixteen->set_settings({.taps = 16, .edge_blur = false});
  (void)amortized->set_settings({.amortized = true, .edge_blur = false});
  const shadows::ResolveInput input{f.gbuffer->depth.id(), f.gbuffer->normal.id(), f.camera.view_projection()};
  for (auto* r : {&*sixteen, &*amortized}) {
    r->render_map(f.fit, [&](const mat4& vp) { f.geometry.draw(r->caster_program(), vp, f.objects); });
    for (int warm = 0; warm < 8; ++warm) r->resolve(input, f.fit);
  }
  const gl::Query begin = gl::Query::create(GL_TIMESTAMP), end = gl::Query::create(GL_TIMESTAMP);
  auto time_one = [&](shadows::GlShadows& r) {
    glQueryCounter(begin.id(), GL_TIMESTAMP);
    r.resolve(input, f.fit);
    glQueryCounter(end.id(), GL_TIMESTAMP);
    return double(end.result() - begin.result()) * 1e-6;
  };
  double sum16 = 0.0, sum_amortized = 0.0;
  for (auto _ : state) {
    const double a = time_one(*sixteen), b = time_one(*amortized);
    sum16 += a;
    sum_amortized += b;
    state.SetIterationTime((a + b) * 1e-3);
  }
  state.counters["ms_16tap"] = sum16 / double(state.iterations());
  state.counters["ms_amortized"] = sum_amortized / double(state.iterations());
  state.counters["ratio"] = sum_amortized / sum16;
  g_paired_ratio = sum_amortized / sum16;
}

void BM_Resolve1Tap(benchmark::State& s) { resolve_pass(s, "1", 1, false); }
void BM_Resolve4Tap(benchmark::State& s) { resolve_pass(s, "4", 4, false); }
void BM_Resolve16Tap(benchmark::State& s) { resolve_pass(s, "16", 16, false); }
void BM_ResolveAmortized4Tap(benchmark::State& s) { resolve_pass(s, "amortized", 4, true); }

}  // namespace

BENCHMARK(BM_TimerFloor)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_Resolve1Tap)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_Resolve4Tap)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_Resolve16Tap)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_ResolveAmortized4Tap)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_PairedAmortizedVs16Tap)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(30);

int main(int argc, char** argv) {
  // Our own --size WxH, before Google Benchmark sees the arguments.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--size") == 0 && i + 1 < argc &&
        std::sscanf(argv[i + 1], "%dx%d", &g_size.x, &g_size.y) == 2 && g_size.x > 0 && g_size.y > 0) {
      ++i;
      continue;
    }
    rest.push_back(argv[i]);
  }
  int rest_count = int(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const Fixture& f = Fixture::get();
  std::printf("renderer: %s, %dx%d, shadow map 2048\n", f.context->renderer().c_str(), g_size.x, g_size.y);
  if (g_paired_ratio > 0.0)
    std::printf("amortized 4-tap / 16-tap resolve GPU time, alternating: %.3f (goal <= 0.4)\n", g_paired_ratio);
  if (g_min_ms.count("16") && g_min_ms.count("amortized") && g_min_ms.count("1") && g_min_ms["16"] > 0.0) {
    const double a = g_min_ms["amortized"], s16 = g_min_ms["16"], s1 = g_min_ms["1"];
    std::printf(
        "amortized 4-tap / 16-tap resolve GPU time (fastest iterations): %.3f ms / %.3f ms = %.3f (goal <= 0.4)\n", a,
        s16, a / s16);
    // What the taps cost above the 1-tap pass (its fetches, reprojection maths and writes).
    if (s16 > s1)
      std::printf("above the 1-tap pass (%.3f ms): %.3f ms / %.3f ms = %.3f\n", s1, a - s1, s16 - s1,
                  (a - s1) / (s16 - s1));
  }
  return 0;
}
