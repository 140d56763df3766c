// libFuzzer target for the package reader: whatever the bytes, Package::open and
// every read (geometry, CBH, texture chunks) either succeed or return an error; never a crash, a hang, an
// out-of-bounds access (AddressSanitizer) or an allocation beyond the input's size.
// The fuzz build accepts any checksum (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION),
// so mutations reach the decoders and the structural checks behind them.
//
//   build/fuzz/bin/fuzz_package -max_total_time=30 CORPUS_DIR   (scripts/test.sh seeds CORPUS_DIR)
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The reader works on files (positioned reads): one scratch file per process.
  struct Scratch {
    std::string path = "/tmp/ictinus_fuzz_package_" + std::to_string(::getpid()) + ".ipb";
    ~Scratch() { std::remove(path.c_str()); }
  };
  static const Scratch scratch;
  const std::string& path = scratch.path;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  auto package = ictinus::streaming::Package::open(path);
  if (!package) return 0;
  const auto& info = package->info();
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
    for (int lod = 0; lod < info.lod_count; ++lod) (void)package->read_lod(c, lod, /*textures=*/true);
  (void)ictinus::pipeline::read_cbh(*package);
  if (info.has_textures) (void)ictinus::pipeline::read_textures(*package);
  if (info.cbh_atlas_size > 0) (void)package->read_cbh_atlas();
  return 0;
}
