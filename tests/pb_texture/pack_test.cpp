// ictinus-pack --textures end to end on the open lion head: the .ipt beside the
// .ipb reads back with one texture per cluster of the package, and report.json's
// texture figures agree with the files (efficiency from the texel counts stored in
// the .ipt, zero flipped UV triangles at every LOD of the .ipb's buffers).
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/texture_package.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kLion = fs::path(ICTINUS_DATA_DIR) / "meshes/lion-head.off";

int run(const std::string& args, const fs::path& log) {
  const std::string command = std::string(PACK_EXE) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// An empty folder for one test's files.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST(PbTexturePack, WritesTexturesBesideThePackageAndReportsThem) {
  if (!fs::exists(kLion)) GTEST_SKIP() << kLion << " missing: run scripts/setup.sh";
  const fs::path dir = fresh_dir("ictinus_pb_texture_pack");
  const fs::path ipb = dir / "lion.ipb", report = dir / "report.json";
  ASSERT_EQ(run(kLion.string() + " -o " + ipb.string() + " --textures --texels 262144 --threads 2 --report " +
                    report.string(),
                dir / "log.txt"),
            0)
      << slurp(dir / "log.txt");
  auto package = streaming::Package::open(ipb);
  ASSERT_TRUE(package) << package.error().message;
  auto mesh = pipeline::read_mesh(*package);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  auto textures = pb_texture::read_texture_package(dir / "lion.ipt");
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  EXPECT_EQ(textures->clusters.size(), mesh->clusters.size());
  EXPECT_EQ(textures->lod_count, mesh->lod_count);
  EXPECT_TRUE(mesh->has_uvs);

  const auto json = nlohmann::json::parse(slurp(report))["textures"];
  double chart = 0.0, all = 0.0;
  for (const pb_texture::ClusterTexture& t : textures->clusters) {
    chart += double(t.chart_texels);
    all += double(t.size) * t.size;
  }
  EXPECT_NEAR(json["atlas_efficiency"].get<double>(), chart / all, 1e-9);
  EXPECT_GE(json["atlas_efficiency"].get<double>(), 0.7);
  ASSERT_EQ(json["flipped_uv_triangles_per_lod"].size(), std::size_t(mesh->lod_count));
  for (const auto& n : json["flipped_uv_triangles_per_lod"]) EXPECT_EQ(n.get<int>(), 0);
  ASSERT_EQ(json["charts"].size(), mesh->clusters.size());
  for (std::size_t c = 0; c < json["charts"].size(); ++c) {
    const auto& entry = json["charts"][c];
    EXPECT_LE(entry["stretch"].get<double>(), entry["stretch_initial"].get<double>()) << "chart " << c;
    EXPECT_FLOAT_EQ(float(entry["stretch"].get<double>()), textures->clusters[c].stretch) << "chart " << c;
    EXPECT_EQ(entry["texture_size"].get<int>(), textures->clusters[c].size);
    EXPECT_GE(entry["levels"].get<int>(), 1) << "chart " << c;
    // A chart split for its stretch names the stretch of the chart it came
    // from, which was over the default bound; any other names its own.
    if (entry["split"].get<bool>())
      EXPECT_GT(entry["stretch_before_split"].get<double>(), pb_texture::ChartOptions{}.max_stretch) << "chart " << c;
    else
      EXPECT_EQ(entry["stretch_before_split"].get<double>(), entry["stretch"].get<double>()) << "chart " << c;
  }
  fs::remove_all(dir);
}

// --several-charts: the lion's 3 input clusters stay 3 (by default its 5 charts
// become 5 clusters), each cluster's texture in the package; a texture side too
// small for a cluster's charts is one line naming the cluster.
TEST(PbTexturePack, SeveralChartsKeepTheInputClusters) {
  if (!fs::exists(kLion)) GTEST_SKIP() << kLion << " missing: run scripts/setup.sh";
  const fs::path dir = fresh_dir("ictinus_pb_texture_pack_several");
  const fs::path ipb = dir / "lion.ipb", report = dir / "report.json";
  const std::string common = kLion.string() + " -o " + ipb.string() + " --textures --texels 262144 --threads 2 ";
  ASSERT_EQ(run(common + "--several-charts --report " + report.string(), dir / "log.txt"), 0) << slurp(dir / "log.txt");
  const auto json = nlohmann::json::parse(slurp(report))["textures"];
  const std::size_t input = json["input_clusters"].get<std::size_t>();
  EXPECT_EQ(json["clusters"].get<std::size_t>(), input);
  EXPECT_GT(json["charts"].size(), input) << "some input cluster is not a disk";
  for (const auto& n : json["flipped_uv_triangles_per_lod"]) EXPECT_EQ(n.get<int>(), 0);
  auto package = streaming::Package::open(ipb);
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->info().clusters.size(), input);
  auto textures = pipeline::read_textures(*package);
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  EXPECT_EQ(textures->clusters.size(), input);

  EXPECT_EQ(run(common + "--several-charts --max-texture-size 16", dir / "log.txt"), 1);
  const std::string log = slurp(dir / "log.txt");
  // One error line (after the progress lines of the work done before it).
  const std::size_t error = log.find("ictinus-pack: ");
  ASSERT_NE(error, std::string::npos) << log;
  EXPECT_EQ(log.find("ictinus-pack: ", error + 1), std::string::npos) << log;
  EXPECT_NE(log.find("lion-head.off: layout: cluster", error), std::string::npos) << log;
  EXPECT_EQ(log.find('\n', error), log.size() - 1) << log;
  fs::remove_all(dir);
}

// --ao-texture: every cluster LOD of the package carries its half-resolution AO
// ((size >> lod) / 2)^2, one channel; the lion's head is not convex, so some
// texels are occluded, and most of an outward surface sees most of the sky.
TEST(PbTexturePack, AoTextureRaysBakeTheHalfResolutionAo) {
  if (!fs::exists(kLion)) GTEST_SKIP() << kLion << " missing: run scripts/setup.sh";
  const fs::path dir = fresh_dir("ictinus_pb_texture_pack_ao");
  const fs::path ipb = dir / "lion.ipb", report = dir / "report.json";
  ASSERT_EQ(run(kLion.string() + " -o " + ipb.string() + " --textures --texels 65536 --ao-texture 16 --threads 2 " +
                    "--report " + report.string(),
                dir / "log.txt"),
            0)
      << slurp(dir / "log.txt");
  auto package = streaming::Package::open(ipb);
  ASSERT_TRUE(package) << package.error().message;
  auto textures = pipeline::read_textures(*package);
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  std::size_t texels = 0, occluded = 0;
  double sum = 0.0;
  for (const pb_texture::ClusterTexture& t : textures->clusters) {
    ASSERT_EQ(t.occlusion.size(), std::size_t(textures->lod_count));
    for (int lod = 0; lod < textures->lod_count; ++lod) {
      const Image8& ao = t.occlusion[std::size_t(lod)];
      EXPECT_EQ(ao.width, (t.size >> lod) / 2);
      EXPECT_EQ(ao.height, (t.size >> lod) / 2);
      EXPECT_EQ(ao.channels, 1);
    }
    for (std::uint8_t v : t.occlusion[0].pixels) {
      sum += v / 255.0;
      occluded += v < 128;
      ++texels;
    }
  }
  ASSERT_GT(texels, 0u);
  std::printf("lion AO texels: %zu, mean AO %.3f, %zu below 1/2\n", texels, sum / double(texels), occluded);
  EXPECT_GT(occluded, 0u);
  EXPECT_GT(sum / double(texels), 0.5);
  EXPECT_EQ(nlohmann::json::parse(slurp(report))["textures"]["ao_texture_rays"].get<int>(), 16);
  // The .ipt beside it carries the same AO.
  auto ipt = pb_texture::read_texture_package(dir / "lion.ipt");
  ASSERT_TRUE(ipt.ok()) << ipt.error().message;
  ASSERT_EQ(ipt->clusters.size(), textures->clusters.size());
  for (std::size_t c = 0; c < ipt->clusters.size(); ++c)
    for (int lod = 0; lod < textures->lod_count; ++lod)
      EXPECT_EQ(ipt->clusters[c].occlusion.at(std::size_t(lod)).pixels,
                textures->clusters[c].occlusion[std::size_t(lod)].pixels)
          << "cluster " << c << " LOD " << lod;
  // Without --textures there is no atlas to bake into: one line.
  EXPECT_EQ(run(kLion.string() + " -o " + ipb.string() + " --ao-texture 16", dir / "log.txt"), 1);
  const std::string log = slurp(dir / "log.txt");
  EXPECT_NE(log.find("--ao-texture"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  fs::remove_all(dir);
}

TEST(PbTexturePack, BadInputIsOneLineNamingIt) {
  const fs::path dir = fresh_dir("ictinus_pb_texture_pack_bad");
  EXPECT_EQ(run("/no/such/mesh.off -o " + (dir / "x.ipb").string() + " --textures", dir / "log.txt"), 1);
  const std::string log = slurp(dir / "log.txt");
  EXPECT_NE(log.find("/no/such/mesh.off"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(run(kLion.string() + " -o " + (dir / "x.ipb").string() + " --textures --material texture", dir / "log.txt"),
            0);
  EXPECT_NE(slurp(dir / "log.txt").find("base-colour texture"), std::string::npos) << slurp(dir / "log.txt");
  fs::remove_all(dir);
}
