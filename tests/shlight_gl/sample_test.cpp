// shlight_sample end to end, headless. Under a constant sky the irradiance view is
// one exact colour: the tone-mapped pi L / pi = L, through EXR reading, SH
// projection, the Cartesian packing, the shader and the display transform. The AO
// view is white on open ground and darker where the mesh meets it. Cycling the
// skies visits them in order with fades in [0, 1]; two constant skies held at a fade
// weight give the mixed value exactly; bad input is one line.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

class ShlightSample : public sample_test::SampleTest {
 protected:
  sample_test::SampleRun sample(const std::string& args) const { return run(SAMPLE_EXE, args); }
};

// 1 - exp(-x), then sRGB encoding, to 8 bits: the display transform of lighting.glsl.
int display(float x) {
  const float c = 1.0f - std::exp(-x);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return int(std::lround(s * 255.0f));
}

TEST_F(ShlightSample, ConstantSkyIrradianceViewIsExact) {
  const fs::path sky = dir_ / "constant.exr";
  ASSERT_TRUE(save_exr(sky, ImageF(128, 64, 3, 0.5f)).ok());
  const fs::path out = dir_ / "irradiance.png";
  const auto r = sample("--size 96x64 --rays 4 --exposure 1 --sky " + sky.string() +
                        " --debug-view irradiance --capture " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto image = load_image_8bit(out);
  ASSERT_TRUE(image.ok()) << image.error().message;
  const int expected = display(0.5f);
  int worst = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(image->at(x, y, c)) - expected));
  EXPECT_LE(worst, 1) << "expected every pixel at " << expected;
}

TEST_F(ShlightSample, TwoConditionsCrossFadeInOnePass) {
  // Constant skies 0.2 and 1.4 faded at 0.25: every pixel (mesh, ground and sky) at
  // the display value of mix(0.2, 1.4, 0.25) = 0.5.
  const fs::path a = dir_ / "a.exr", b = dir_ / "b.exr";
  ASSERT_TRUE(save_exr(a, ImageF(128, 64, 3, 0.2f)).ok());
  ASSERT_TRUE(save_exr(b, ImageF(128, 64, 3, 1.4f)).ok());
  const fs::path out = dir_ / "fade.png";
  const auto r = sample("--size 96x64 --rays 4 --exposure 1 --sky " + a.string() + " --sky-b " + b.string() +
                        " --fade 0.25 --debug-view irradiance --capture " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto image = load_image_8bit(out);
  ASSERT_TRUE(image.ok());
  const int expected = display(0.5f);
  int worst = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(image->at(x, y, c)) - expected));
  EXPECT_LE(worst, 1) << "expected every pixel at " << expected;
}

TEST_F(ShlightSample, AoViewIsWhiteOnOpenGroundAndDarkAtTheContact) {
  const fs::path sky = dir_ / "constant.exr";
  ASSERT_TRUE(save_exr(sky, ImageF(128, 64, 3, 0.5f)).ok());
  const fs::path out = dir_ / "ao.png", stats = dir_ / "stats.json";
  const auto r = sample("--size 160x120 --rays 32 --sky " + sky.string() + " --debug-view ao --capture " +
                        out.string() + " --stats " + stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto image = load_image_8bit(out);
  ASSERT_TRUE(image.ok());
  int white = 0, dark = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x) {
      white += image->at(x, y, 0) == 255;
      dark += image->at(x, y, 0) < 128;
    }
  EXPECT_GT(white, image->width * image->height / 10) << "open ground should be unoccluded";
  EXPECT_GT(dark, 20) << "the mesh's underside and contact should be occluded";
  const auto doc = nlohmann::json::parse(sample_test::slurp(stats));
  EXPECT_GT(doc["frames"][0]["ao_mean"].get<double>(), 0.3);
  EXPECT_LT(doc["frames"][0]["ao_mean"].get<double>(), 1.0);
}

TEST_F(ShlightSample, CyclesTheSkiesInOrderWithFades) {
  if (!fs::exists(fs::path(ICTINUS_DATA_DIR) / "skies/sunrise.exr")) GTEST_SKIP() << "run scripts/setup.sh";
  const fs::path stats = dir_ / "stats.json";
  const auto r = sample("--size 64x48 --rays 2 --frames 9 --stats " + stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto frames = nlohmann::json::parse(sample_test::slurp(stats))["frames"];
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_EQ(frames[0]["sky_a"], "sunrise");
  EXPECT_EQ(frames[0]["fade"].get<double>(), 0.0);
  EXPECT_EQ(frames[8]["sky_a"], "studio");
  bool faded = false;
  for (const auto& f : frames) {
    const double fade = f["fade"].get<double>();
    EXPECT_GE(fade, 0.0);
    EXPECT_LE(fade, 1.0);
    faded |= fade > 0.0 && fade < 1.0;
  }
  EXPECT_TRUE(faded) << "some frame should be between two skies";
  // The sunrise sun: distinct and a few degrees above the horizon.
  EXPECT_TRUE(frames[0]["sun_distinct"].get<bool>());
  EXPECT_GT(frames[0]["sun_direction"][1].get<double>(), 0.05);
}

TEST_F(ShlightSample, BadInputFailsWithOneLineNamingIt) {
  sample_test::expect_one_line_error(sample("--sky /no/such/sky.exr"), "/no/such/sky.exr");
  const fs::path sky = dir_ / "square.exr";
  ASSERT_TRUE(save_exr(sky, ImageF(32, 32, 3, 1.0f)).ok());
  sample_test::expect_one_line_error(sample("--sky " + sky.string()), "square.exr");
  const fs::path good = dir_ / "good.exr";
  ASSERT_TRUE(save_exr(good, ImageF(32, 16, 3, 1.0f)).ok());
  sample_test::expect_one_line_error(sample("--sky " + good.string() + " /no/such/mesh.off"), "/no/such/mesh.off");
}

}  // namespace
