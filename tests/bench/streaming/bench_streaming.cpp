// Streaming benchmarks:
//  - per-frame CPU of LOD selection + priorities + the CBH cut, 10k and 100k clusters;
//  - package bytes per input triangle on a real scan (all LODs, vertex data included);
//  - the extra memory prefetching keeps resident along a camera path.
//
//   build-bench/bin/bench_streaming [MESH]      (default: bunny00.off from scripts/setup.sh)
#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/streaming/residency.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

using namespace ictinus;

namespace {

constexpr int kLods = 5;

// Spheres of radius ~1 on a jittered grid over rolling terrain: a big scan's clusters.
std::vector<Sphere> cluster_field(std::size_t count) {
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(double(count))));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> jitter(-0.4f, 0.4f), radius(0.8f, 1.2f);
  std::vector<Sphere> out;
  for (std::size_t i = 0; out.size() < count; ++i) {
    const float x = 1.6f * (float(i % side) - 0.5f * float(side)) + jitter(rng);
    const float z = 1.6f * (float(i / side) - 0.5f * float(side)) + jitter(rng);
    out.push_back({{x, 3.0f * std::sin(0.05f * x) * std::cos(0.04f * z), z}, radius(rng)});
  }
  return out;
}

struct Scene {
  std::vector<Sphere> spheres;
  cbh::Hierarchy tree;
  streaming::Residency residency;
  LodBands bands{.k = LodBands::min_k(1.2f, 0.5f), .s = 0.5f, .lod_count = kLods};
};

// A buffer of LOD l holds ~4096 / 4^l triangles: sizes as a real package's.
Scene make_scene(std::size_t clusters, bool prefetch) {
  Scene s;
  s.spheres = cluster_field(clusters);
  s.tree = cbh::build_hierarchy(s.spheres, std::vector<std::uint32_t>(clusters, 3 * 64));
  std::vector<std::uint64_t> sizes(clusters * kLods);
  for (std::size_t b = 0; b < sizes.size(); ++b) sizes[b] = (4096u >> (2 * (b % kLods))) * 40u;
  streaming::ResidencyOptions o;
  o.prefetch = prefetch;
  o.system_budget = 1ull << 40;  // unbounded here: the figure is what each policy wants
  o.video_budget = 1ull << 40;
  o.upload_budget = 1ull << 40;
  o.max_loads_in_flight = 1 << 30;
  s.residency.reset(static_cast<std::uint32_t>(clusters), kLods, sizes, sizes, o);
  return s;
}

void BM_FrameCpu(benchmark::State& state) {
  Scene s = make_scene(static_cast<std::size_t>(state.range(0)), true);
  const float radius = s.tree.nodes[static_cast<std::size_t>(s.tree.root)].bounds.radius;
  cbh::Cut cut;
  cut.reserve(s.tree);
  std::uint64_t frame = 0;
  for (auto _ : state) {
    // The camera circles inside the field, so LODs and priorities change every frame.
    const float a = 0.01f * float(frame);
    Camera camera;
    camera.eye = {0.3f * radius * std::cos(a), 8.0f, 0.3f * radius * std::sin(a)};
    camera.target = camera.eye + vec3{-std::sin(a), -0.1f, std::cos(a)};
    camera.z_far = 4.0f * radius;
    for (std::uint32_t c = 0; c < s.spheres.size(); ++c)
      s.residency.want(c, streaming::continuous_lod(s.bands, s.spheres[c], camera.eye));
    s.residency.plan(++frame);
    for (std::uint32_t b : s.residency.loads()) s.residency.on_loaded(b);
    cbh::select_cut(s.tree, camera.frustum(), s.bands, camera.eye, cut);
    benchmark::DoNotOptimize(cut.ranges.data());
  }
  state.SetLabel("LOD selection + priorities + CBH cut");
}
BENCHMARK(BM_FrameCpu)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);

// Bytes per input triangle of a real scan's package.
void package_figures(const std::filesystem::path& mesh_path) {
  auto mesh = load_mesh(mesh_path);
  if (!mesh) {
    std::printf("\npackage: %s (run scripts/setup.sh)\n", mesh.error().message.c_str());
    return;
  }
  auto pm = pb_geometry::build_progressive_mesh(*mesh);
  auto coarse = cbh::build_coarse_buffer(*pm);
  const auto path = std::filesystem::temp_directory_path() / "ictinus_bench_streaming.ipb";
  auto report = pipeline::write_package(path, *pm, *coarse);
  std::filesystem::remove(path);
  if (!pm || !coarse || !report) return;
  const double triangles = double(mesh->indices.size() / 3);
  std::printf("\npackage of %s: %zu triangles, %zu clusters x %d LODs\n", mesh_path.filename().c_str(),
              mesh->indices.size() / 3, pm->clusters.size(), pm->lod_count);
  std::printf("  file %.0f bytes = %.2f bytes per input triangle (raw %.2f)\n", double(report->file_bytes),
              double(report->file_bytes) / triangles, double(report->raw_bytes) / triangles);
  for (int k = 0; k < streaming::kChunkKinds; ++k)
    std::printf("    %-24s %.2f bytes/triangle\n", streaming::to_string(streaming::ChunkKind(k)),
                double(report->bytes_per_kind[k]) / triangles);
}

// What prefetching keeps resident beyond the active buffers, along a path through
// the field: priority 2 buffers in video memory, priorities 1 and 2 in system memory.
void prefetch_figures() {
  Scene s = make_scene(10'000, true);
  const float radius = s.tree.nodes[static_cast<std::size_t>(s.tree.root)].bounds.radius;
  double bytes[4] = {};
  for (int f = 0; f < 600; ++f) {
    const float t = float(f) / 600.0f;
    const vec3 eye{(t - 0.5f) * radius, 6.0f, 0.2f * radius * std::sin(6.0f * t)};
    for (std::uint32_t c = 0; c < s.spheres.size(); ++c)
      s.residency.want(c, streaming::continuous_lod(s.bands, s.spheres[c], eye));
    s.residency.plan(std::uint64_t(f + 1));
    for (std::uint32_t b : s.residency.loads()) s.residency.on_loaded(b);
    for (std::uint32_t b = 0; b < s.spheres.size() * kLods; ++b)
      bytes[s.residency.priority(b)] += double((4096u >> (2 * (b % kLods))) * 40u);
  }
  std::printf(
      "\nprefetching (10k clusters, 600 frames, e_video 0.75, e_system 1.0), relative to the active buffers:\n"
      "  video memory +%.0f%% (priority 2), system memory +%.0f%% (priorities 1 and 2)\n",
      100.0 * bytes[2] / bytes[3], 100.0 * (bytes[1] + bytes[2]) / bytes[3]);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const std::filesystem::path mesh =
      argc > 1 ? std::filesystem::path(argv[1]) : std::filesystem::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  package_figures(mesh);
  prefetch_figures();
  return 0;
}
