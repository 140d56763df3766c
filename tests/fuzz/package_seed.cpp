// Writes a small valid package into a folder: the fuzzer's seed corpus.
//   fuzz_package_seed CORPUS_DIR
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_package_seed CORPUS_DIR\n");
    return 1;
  }
  using namespace ictinus;
  std::filesystem::create_directories(argv[1]);
  auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(2),
                                                {.lod_count = 2, .cluster_triangles = 64});
  if (!pm) return 1;
  auto coarse = cbh::build_coarse_buffer(*pm);
  if (!coarse) return 1;
  // Small synthetic textures (a gradient with a little noise) for the textured seed:
  // its texture chunks take both codecs (zstd, texel prediction then zstd).
  pb_texture::TextureSet textures;
  textures.lod_count = pm->lod_count;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c) {
    pb_texture::ClusterTexture t;
    t.size = 8;
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const int side = t.size >> lod;
      Image8 albedo(side, side, 4, 255), normal(side, side, 4, 255);
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x)
          for (int k = 0; k < 3; ++k) {
            albedo.at(x, y, k) = std::uint8_t(x * 9 + y * 5 + k * 40 + int(c) * 3 + (x * y) % 3);
            normal.at(x, y, k) = std::uint8_t(128 + (k == 0 ? x : y) * 4);
          }
      t.albedo.push_back(std::move(albedo));
      t.normal.push_back(std::move(normal));
    }
    textures.clusters.push_back(std::move(t));
  }
  for (const int variant : {0, 1, 2}) {
    const bool quantize = variant != 1;
    streaming::WriteOptions options;
    options.quantize = quantize;
    const auto path = std::filesystem::path(argv[1]) / (variant == 2 ? "textured.ipb"
                                                        : quantize   ? "quantized.ipb"
                                                                     : "lossless.ipb");
    if (auto r = pipeline::write_package(path, *pm, *coarse, options, {variant == 2 ? &textures : nullptr}); !r) {
      std::fprintf(stderr, "%s\n", r.error().message.c_str());
      return 1;
    }
  }
  return 0;
}
