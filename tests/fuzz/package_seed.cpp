// Writes a small valid package into a folder: the fuzzer's seed corpus.
//   fuzz_package_seed CORPUS_DIR
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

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
  for (const bool quantize : {true, false}) {
    streaming::WriteOptions options;
    options.quantize = quantize;
    const auto path = std::filesystem::path(argv[1]) / (quantize ? "quantized.ipb" : "lossless.ipb");
    if (auto r = streaming::write_package(path, *pm, *coarse, options); !r) {
      std::fprintf(stderr, "%s\n", r.error().message.c_str());
      return 1;
    }
  }
  return 0;
}
