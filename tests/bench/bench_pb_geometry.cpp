// Preprocess throughput of pb_geometry (input triangles per second), side by side
// with meshoptimizer's meshopt_simplify doing the same per-level 1/4 reduction on
// the same meshes without boundary constraints, clusters or buffers: the floor a
// constrained, clustered build is measured against.
//
// The like-for-like figure is the build's simplify_s (the simplifier alone: its
// setup, which checks the mesh is a manifold, every level's decimation and each
// level's extraction; not clustering or buffers) against the meshopt chain's time
// per iteration, which also includes meshopt's own per-call setup. Both report the
// triangles left at each level (L1..L4) so the steps can be seen to match, and the
// run ends with the ratio per input.
//
//   cmake -S . -B build-rel -G Ninja -DCMAKE_BUILD_TYPE=Release -DICTINUS_BUILD_BENCHMARKS=ON
//   cmake --build build-rel --target bench_pb_geometry && ./build-rel/bin/bench_pb_geometry
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace {

using namespace ictinus;

constexpr int kLodCount = 5;

// Per input, seconds per run: the build's simplify_s and the meshopt chain's.
std::map<std::string, std::pair<double, double>> g_seconds;

// 4:1 midpoint subdivision (shared edge midpoints, so the result stays closed).
Mesh subdivide(const Mesh& in) {
  Mesh out;
  out.positions = in.positions;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto [it, inserted] = midpoints.emplace(key, std::uint32_t(out.positions.size()));
    if (inserted) out.positions.push_back(0.5f * (in.positions[a] + in.positions[b]));
    return it->second;
  };
  out.indices.reserve(in.indices.size() * 4);
  for (std::size_t i = 0; i < in.indices.size(); i += 3) {
    const std::uint32_t a = in.indices[i], b = in.indices[i + 1], c = in.indices[i + 2];
    const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    out.indices.insert(out.indices.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
  }
  return out;
}

void build(benchmark::State& state, const Mesh* mesh, std::string name) {
  pb_geometry::BuildOptions options;
  options.lod_count = kLodCount;
  options.threads = 1;  // like for like with meshopt_simplify, which is single-threaded
  pb_geometry::BuildReport report;
  for (auto _ : state) {
    auto built = pb_geometry::build_progressive_mesh(*mesh, options, {}, &report);
    if (!built) state.SkipWithError(built.error().message.c_str());
    benchmark::DoNotOptimize(built);
  }
  state.counters["triangles/s"] =
      benchmark::Counter(double(mesh->triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["simplify_s"] = report.simplification_seconds;
  g_seconds[name].first = report.simplification_seconds;
  for (std::size_t lod = 1; lod < std::size_t(kLodCount); ++lod) {
    double triangles = 0.0;
    for (const auto& c : report.clusters) triangles += double(c.lods[lod].triangles);
    state.counters["L" + std::to_string(lod)] = triangles;
  }
  state.counters["buffers_s"] = report.buffer_seconds;
  state.counters["peak_MiB"] = double(report.peak_memory_bytes) / (1024.0 * 1024.0);
}

// The same chain with meshopt_simplify: each level 1/4 of the previous level's
// triangles (which is ~1/4 of its vertices), no error limit.
void meshopt_chain(benchmark::State& state, const Mesh* mesh, std::string name) {
  std::vector<unsigned int> level, next;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    level.assign(mesh->indices.begin(), mesh->indices.end());
    for (int i = 1; i < kLodCount; ++i) {
      next.resize(level.size());
      const std::size_t target = (level.size() / 3 / 4) * 3;
      next.resize(meshopt_simplify(next.data(), level.data(), level.size(), &mesh->positions[0].x,
                                   mesh->positions.size(), sizeof(vec3), target, 1e30f, 0, nullptr));
      level.swap(next);
      state.counters["L" + std::to_string(i)] = double(level.size() / 3);
    }
    benchmark::DoNotOptimize(level.data());
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  g_seconds[name].second = seconds;  // the last iteration's, like the build's simplify_s
  state.counters["triangles/s"] =
      benchmark::Counter(double(mesh->triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir = std::filesystem::path(ICTINUS_DATA_DIR) / "meshes";
  auto elephant = load_mesh(dir / "refined_elephant.off");
  auto bunny = load_mesh(dir / "bunny00.off");
  if (!elephant || !bunny) {
    std::fprintf(stderr, "bench_pb_geometry: %s\n", (!elephant ? elephant : bunny).error().message.c_str());
    return 1;
  }
  const Mesh big_bunny = subdivide(subdivide(*bunny));  // 16 x 75,408 = 1,206,528 triangles
  struct Input {
    const char* name;
    const Mesh* mesh;
    int iterations;
  };
  for (const Input& input : {Input{"refined_elephant", &elephant.value(), 3}, Input{"bunny_x16", &big_bunny, 1}}) {
    benchmark::RegisterBenchmark((std::string("build_progressive_mesh/") + input.name).c_str(), build, input.mesh,
                                 input.name)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(input.iterations);
    benchmark::RegisterBenchmark((std::string("meshopt_simplify_chain/") + input.name).c_str(), meshopt_chain,
                                 input.mesh, input.name)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(input.iterations);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  for (const auto& [name, seconds] : g_seconds)
    if (seconds.first > 0.0 && seconds.second > 0.0)
      std::printf("%s: simplify %.3f s, meshopt_simplify chain %.3f s: %.2fx\n", name.c_str(), seconds.first,
                  seconds.second, seconds.first / seconds.second);
  benchmark::Shutdown();
  return 0;
}
