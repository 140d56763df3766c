// pb_texture_sample end to end, headless, default input (the bunny in marble):
// the charts view shows one colour per cluster, the stats report the atlas
// efficiency and the LODs drawn, --force-lod draws every cluster at that LOD,
// both texture blends give the same image, --ao-texture with the occlusion view
// shows grey AO, and bad input is one line naming it.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
const std::string kSmall = "--size 192x192 --texels 262144 ";

class PbTextureSample : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    SampleTest::SetUp();
  }
  nlohmann::json frame_stats(const fs::path& stats) const {
    return nlohmann::json::parse(sample_test::slurp(stats))["frames"][0];
  }
};

}  // namespace

TEST_F(PbTextureSample, ChartsViewShowsEveryClusterAndStatsReportEfficiency) {
  const fs::path image = dir_ / "charts.png", stats = dir_ / "stats.json";
  // No input: the default bunny.
  const auto r =
      run(SAMPLE_EXE, kSmall + "--debug-view charts --capture " + image.string() + " --stats " + stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto frame = frame_stats(stats);
  const int clusters = frame["clusters"].get<int>();
  EXPECT_GE(frame["atlas_efficiency"].get<double>(), 0.7);
  EXPECT_GT(frame["texture_bytes"].get<double>(), 0.0);
  auto png = load_image_8bit(image);
  ASSERT_TRUE(png.ok());
  // Flat chart colours, lit: count colours normalized by their brightest channel
  // (shading scales all three), quantized, ignoring the background.
  std::set<int> colours;
  const Image8& img = *png;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int r8 = img.at(x, y, 0), g8 = img.at(x, y, 1), b8 = img.at(x, y, 2);
      const int m = std::max({r8, g8, b8});
      if (m < 60) continue;  // background and deep shadow
      // Hue-like key: the colour normalized by its brightest channel (shading scales all three).
      colours.insert((r8 * 7 / m) * 64 + (g8 * 7 / m) * 8 + (b8 * 7 / m));
    }
  EXPECT_GE(int(colours.size()), std::min(clusters, 6)) << "the charts view should show several charts";
}

TEST_F(PbTextureSample, ForceLodDrawsEveryClusterAtThatLod) {
  const fs::path stats = dir_ / "stats.json", image = dir_ / "lod2.png";
  const auto r = run(SAMPLE_EXE, kSmall + "--force-lod 2 --capture " + image.string() + " --stats " + stats.string() +
                                     " " + kBunny.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto frame = frame_stats(stats);
  const auto histogram = frame["lod_histogram"].get<std::vector<int>>();
  ASSERT_EQ(histogram.size(), 5u);
  int drawn = 0;
  for (int n : histogram) drawn += n;
  EXPECT_GT(drawn, 0);
  EXPECT_EQ(histogram[2], drawn);
}

TEST_F(PbTextureSample, OneFetchAndTwoFetchDrawTheSameImage) {
  Image8 images[2];
  for (const bool one : {false, true}) {
    const fs::path image = dir_ / (one ? "one.png" : "two.png");
    const auto r = run(
        SAMPLE_EXE, kSmall + (one ? "--blend one-fetch " : "") + "--capture " + image.string() + " " + kBunny.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto png = load_image_8bit(image);
    ASSERT_TRUE(png.ok());
    images[one] = std::move(*png);
  }
  int worst = 0;
  for (std::size_t i = 0; i < images[0].pixels.size(); ++i)
    worst = std::max(worst, std::abs(int(images[0].pixels[i]) - int(images[1].pixels[i])));
  std::printf("one-fetch vs two-fetch sample images: max channel difference %d\n", worst);
  EXPECT_LE(worst, 1);
}

// --ao-texture bakes AO textures; --debug-view occlusion shows them unlit as grey:
// every covered pixel grey, some dark (the bunny's folds), most light.
TEST_F(PbTextureSample, AoTextureViewShowsGreyOcclusion) {
  const fs::path image = dir_ / "ao.png", stats = dir_ / "stats.json";
  const auto r = run(SAMPLE_EXE, kSmall + "--ao-texture 8 --debug-view occlusion --capture " + image.string() +
                                     " --stats " + stats.string() + " " + kBunny.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(frame_stats(stats)["ao_textures"].get<bool>());
  auto png = load_image_8bit(image);
  ASSERT_TRUE(png.ok());
  std::size_t covered = 0, not_grey = 0, dark = 0, light = 0;
  for (int y = 0; y < png->height; ++y)
    for (int x = 0; x < png->width; ++x) {
      const int r8 = png->at(x, y, 0), g8 = png->at(x, y, 1), b8 = png->at(x, y, 2);
      if (r8 == png->at(0, 0, 0) && g8 == png->at(0, 0, 1) && b8 == png->at(0, 0, 2)) continue;  // background
      ++covered;
      not_grey += r8 != g8 || g8 != b8;
      dark += r8 < 160;
      light += r8 > 200;
    }
  std::printf("AO view: %zu covered pixels, %zu darker than 160, %zu lighter than 200\n", covered, dark, light);
  EXPECT_GT(covered, 1000u);
  EXPECT_EQ(not_grey, 0u);
  EXPECT_GT(dark, 0u);
  EXPECT_GT(2 * light, covered);
}

TEST_F(PbTextureSample, BadInputFailsWithOneLineNamingIt) {
  sample_test::expect_one_line_error(run(SAMPLE_EXE, "/no/such/mesh.off"), "/no/such/mesh.off");
  const fs::path junk = dir_ / "junk.ipb";
  std::ofstream(junk) << "not a package";
  sample_test::expect_one_line_error(run(SAMPLE_EXE, junk.string()), "junk.ipb");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, "--force-lod 99 " + kBunny.string()), "force-lod");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, "--blend three-fetch " + kBunny.string()), "blend");
}
