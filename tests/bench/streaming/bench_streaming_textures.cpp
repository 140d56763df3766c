// Texture chunks of the streaming package, on a real scan with baked textures
// (pb_texture charts + procedural marble, as ictinus-pack --textures):
//  - stored bytes per texel (albedo + normal map, all LODs) for zstd alone on raw
//    RGBA8 and for LOCO-I median prediction then zstd (kCodecTexelPredict), at two
//    zstd levels; the CBH atlas; the geometry's bytes per input triangle beside them;
//  - decode speed: Package::read_texture over every (cluster, LOD), in texels/s.
//
//   build-fast-rel/bin/bench_streaming_textures [MESH]   (default: bunny00.off from scripts/setup.sh)
#include <ictinus/cbh/build.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

using namespace ictinus;

namespace {

struct Scene {
  pb_geometry::ProgressiveMesh pm;
  cbh::CoarseBuffer coarse;  // its UVs in atlas coordinates
  pb_texture::TextureSet textures;
  pb_texture::CoarseAtlas atlas;
  std::size_t triangles = 0;
};

std::optional<Scene> make_scene(const std::filesystem::path& path) {
  auto mesh = load_mesh(path);
  if (!mesh) {
    std::fprintf(stderr, "%s (run scripts/setup.sh)\n", mesh.error().message.c_str());
    return std::nullopt;
  }
  Scene s;
  s.triangles = mesh->indices.size() / 3;
  auto charts = std::make_shared<pb_texture::ChartSet>();
  pb_geometry::BuildOptions build;
  pb_texture::ChartOptions chart_options;
  chart_options.texture.texel_budget = 1 << 20;
  build.chart_uvs = pb_texture::chart_uv_provider(charts, chart_options);
  auto pm = pb_geometry::build_progressive_mesh(*mesh, build);
  if (!pm) return std::nullopt;
  pb_texture::BakeOptions bake;
  bake.lod_count = pm->lod_count;
  bake.material = pb_texture::MaterialSource::kMarble;
  auto textures = pb_texture::bake_textures(*mesh, *charts, bake);
  auto coarse = cbh::build_coarse_buffer(*pm);
  if (!textures || !coarse) return std::nullopt;
  auto atlas = pb_texture::build_coarse_atlas(*pm, *textures);
  if (!atlas || !pb_texture::rewrite_coarse_uvs(*atlas, *coarse)) return std::nullopt;
  s.atlas = std::move(*atlas);
  s.pm = std::move(*pm);
  s.coarse = std::move(*coarse);
  s.textures = std::move(*textures);
  return s;
}

const std::filesystem::path kPackage = std::filesystem::temp_directory_path() / "ictinus_bench_textures.ipb";

void BM_ReadTextures(benchmark::State& state) {
  auto package = streaming::Package::open(kPackage);
  if (!package) {
    state.SkipWithError(package.error().message.c_str());
    return;
  }
  std::size_t texels = 0;
  for (auto _ : state) {
    for (std::uint32_t c = 0; c < package->info().clusters.size(); ++c)
      for (int lod = 0; lod < package->info().lod_count; ++lod) {
        auto t = package->read_texture(c, lod);
        benchmark::DoNotOptimize(t);
        texels += std::size_t(t->albedo.width) * std::size_t(t->albedo.height);
      }
  }
  state.counters["texels/s"] = benchmark::Counter(double(texels), benchmark::Counter::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const std::filesystem::path mesh =
      argc > 1 ? std::filesystem::path(argv[1]) : std::filesystem::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
  auto scene = make_scene(mesh);
  if (!scene) return 1;
  std::size_t texels = 0;
  for (int lod = 0; lod < scene->textures.lod_count; ++lod) texels += scene->textures.texels(lod);
  std::printf("%s: %zu triangles, %zu clusters x %d LODs, %zu texels over all LODs (atlas efficiency %.2f)\n",
              mesh.filename().c_str(), scene->triangles, scene->pm.clusters.size(), scene->pm.lod_count, texels,
              scene->textures.efficiency());
  std::printf("  raw: 8 bytes per texel (RGBA8 albedo + RGBA8 normal map)\n");
  struct Variant {
    const char* name;
    bool predict;
    int level;
  };
  for (const Variant v : {Variant{"zstd 9 on raw RGBA8", false, 9}, Variant{"prediction + zstd 9 (default)", true, 9},
                          Variant{"zstd 19 on raw RGBA8", false, 19}, Variant{"prediction + zstd 19", true, 19}}) {
    streaming::WriteOptions options;
    options.texel_prediction = v.predict;
    options.zstd_level = v.level;
    auto report = pipeline::write_package(kPackage, scene->pm, scene->coarse, options,
                                          {&scene->textures, &scene->atlas.albedo, &scene->atlas.normal});
    if (!report) {
      std::fprintf(stderr, "%s\n", report.error().message.c_str());
      return 1;
    }
    const auto texture = report->bytes_per_kind[int(streaming::ChunkKind::kTexture)];
    const auto atlas = report->bytes_per_kind[int(streaming::ChunkKind::kCbhAtlas)];
    const auto geometry = report->file_bytes - texture - atlas;
    std::printf("  %-30s %.3f bytes per texel; CBH atlas %.0f bytes; geometry %.2f bytes per input triangle\n", v.name,
                double(texture) / double(texels), double(atlas), double(geometry) / double(scene->triangles));
  }
  // The default package again, for the read benchmark.
  if (!pipeline::write_package(kPackage, scene->pm, scene->coarse, {}, {&scene->textures})) return 1;
  benchmark::RegisterBenchmark("BM_ReadTextures", BM_ReadTextures)->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove(kPackage);
  return 0;
}
