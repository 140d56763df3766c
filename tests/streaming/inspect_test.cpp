// ictinus-inspect on a textured package: --verify reads every texture chunk and the
// CBH atlas (exit 0, the JSON says textures are present with their sides and texels
// per LOD), and a damaged texture chunk is exit 1 with one line naming that chunk.
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

struct ToolRun {
  int exit_code = -1;
  std::string out, err;
};

ToolRun inspect(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "out.txt", err = dir / "err.txt";
  const std::string command = std::string(INSPECT_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  ToolRun r;
  const int status = std::system(command.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

TEST(InspectTextures, VerifyReadsTheTexturesAndNamesADamagedChunk) {
  const fs::path dir = fs::temp_directory_path() / "ictinus_inspect_textures";
  fs::create_directories(dir);
  auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(3),
                                                {.lod_count = 3, .cluster_triangles = 256});
  ASSERT_TRUE(pm) << pm.error().message;
  auto coarse = cbh::build_coarse_buffer(*pm);
  ASSERT_TRUE(coarse);
  pb_texture::TextureSet textures;
  textures.lod_count = pm->lod_count;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c) {
    pb_texture::ClusterTexture t;
    t.size = 16;
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const int side = t.size >> lod;
      Image8 image(side, side, 4, 255);
      for (std::size_t i = 0; i < image.pixels.size(); ++i)
        if (i % 4 != 3) image.pixels[i] = std::uint8_t(i * 7 + c);
      t.albedo.push_back(image);
      t.normal.push_back(image);
    }
    textures.clusters.push_back(std::move(t));
  }
  auto atlas = pb_texture::build_coarse_atlas(*pm, textures);
  ASSERT_TRUE(atlas) << atlas.error().message;
  ASSERT_TRUE(pb_texture::rewrite_coarse_uvs(*atlas, *coarse));
  const fs::path path = dir / "textured.ipb";
  ASSERT_TRUE(pipeline::write_package(path, *pm, *coarse, {}, {&textures, &atlas->albedo, &atlas->normal}));

  const ToolRun good = inspect(dir, "--verify --json " + path.string());
  ASSERT_EQ(good.exit_code, 0) << good.err;
  const auto json = nlohmann::json::parse(good.out);
  EXPECT_TRUE(json["verified"].get<bool>());
  const auto& t = json["textures"];
  EXPECT_TRUE(t["present"].get<bool>());
  EXPECT_EQ(t["min_side"].get<int>(), 16);
  EXPECT_EQ(t["max_side"].get<int>(), 16);
  EXPECT_GT(t["cbh_atlas_size"].get<int>(), 0);
  // Texels per LOD: every cluster's (16 >> lod)^2, so each LOD exactly 1/4 of the finer one.
  const auto per_lod = t["texels_per_lod"].get<std::vector<std::uint64_t>>();
  ASSERT_EQ(per_lod.size(), 3u);
  for (int lod = 0; lod < 3; ++lod)
    EXPECT_EQ(per_lod[std::size_t(lod)], pm->clusters.size() * std::size_t(16 >> lod) * std::size_t(16 >> lod));

  auto package = streaming::Package::open(path);
  ASSERT_TRUE(package);
  const streaming::ChunkEntry* e = package->find(2, 1, streaming::ChunkKind::kTexture);
  ASSERT_NE(e, nullptr);
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
  bytes[e->offset + e->stored_bytes / 2] ^= 0x08;
  const fs::path damaged = dir / "damaged.ipb";
  std::ofstream(damaged, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  EXPECT_EQ(inspect(dir, damaged.string()).exit_code, 0) << "without --verify only the table of contents is read";
  const ToolRun bad = inspect(dir, "--verify " + damaged.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("damaged.ipb"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("(cluster 2, LOD 1, texture): checksum mismatch"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  fs::remove_all(dir);
}

}  // namespace
