// shadows_sample end to end, headless: the shadow debug view shows lit, shadowed
// and penumbra pixels; 16 taps make wider soft edges than 1 tap; a mesh on the
// ground adds its shadow; the stats carry every pass's GPU time; bad input is one
// line on stderr.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

struct Grey {
  std::size_t white = 0, black = 0, between = 0;
};

Grey classify(const Image8& image) {
  Grey g;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const int v = image.at(x, y, 0);
      g.white += v >= 250;
      g.black += v <= 5;
      g.between += v > 20 && v < 235;
    }
  return g;
}

double mean_absolute_difference(const Image8& a, const Image8& b) {
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) sum += std::abs(int(a.at(x, y, 0)) - int(b.at(x, y, 0))) / 255.0;
  return sum / (double(a.width) * a.height);
}

class ShadowsSample : public sample_test::SampleTest {
 protected:
  sample_test::SampleRun sample(const std::string& args) const { return run(SAMPLE_EXE, args); }
  Image8 shadow_view(const std::string& args, const std::string& name, const std::string& size = "256x144") const {
    const fs::path png = dir_ / (name + ".png");
    const auto r = sample("--size " + size + " --debug-view shadow --capture " + png.string() + " " + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto image = load_image_8bit(png);
    EXPECT_TRUE(image.ok()) << png;
    return image.ok() ? std::move(*image) : Image8{};
  }
};

TEST_F(ShadowsSample, DefaultSceneShowsLitShadowedAndPenumbraAndTimesEveryPass) {
  const fs::path stats = dir_ / "stats.json";
  // A still camera (the headless turntable would show the back of the row last).
  const fs::path path = write_path(R"({"normalized": true, "keyframes": [
    {"time": 0, "eye": [0.7, 0.8, 2.3], "target": [0, 0, 0]}, {"time": 1, "eye": [0.7, 0.8, 2.3], "target": [0, 0, 0]}]})");
  const Image8 image =
      shadow_view("--frames 4 --camera-path " + path.string() + " --stats " + stats.string(), "default");
  ASSERT_FALSE(image.empty());
  const Grey g = classify(image);
  const std::size_t n = std::size_t(image.width) * image.height;
  EXPECT_GT(g.white, n * 3 / 10) << "most of the view (ground, sky) is lit";
  EXPECT_GT(g.black, n / 50) << "the columns cast shadows";
  EXPECT_GT(g.between, 50u) << "PCF gives soft edges";
  const auto doc = nlohmann::json::parse(sample_test::slurp(stats));
  ASSERT_EQ(doc["frames"].size(), 4u);
  int timed = 0;
  for (const auto& frame : doc["frames"]) {
    for (const char* key : {"shadow_map_ms", "shadow_resolve_ms", "edge_blur_ms"})
      ASSERT_TRUE(frame.contains(key)) << key;
    if (frame["shadow_map_ms"].is_number() && frame["shadow_resolve_ms"].is_number() &&
        frame["edge_blur_ms"].is_number()) {
      ++timed;
      EXPECT_GT(frame["shadow_resolve_ms"].get<double>(), 0.0);
    }
  }
  EXPECT_GT(timed, 0) << "no frame carries the GPU times";
}

TEST_F(ShadowsSample, SixteenTapsSoftenMoreThanOne) {
  const Grey one = classify(shadow_view("--pcf 1 --no-edge-blur", "one"));
  const Grey sixteen = classify(shadow_view("--pcf 16 --no-edge-blur", "sixteen"));
  EXPECT_GT(sixteen.between, one.between * 3 / 2) << "1 tap: " << one.between << ", 16 taps: " << sixteen.between;
}

// The sample's --amortized path with a still camera: after 20 frames its shadow view
// is closer to 16-tap than plain 4-tap is, and within 0.02 of it on average.
TEST_F(ShadowsSample, AmortizedStillCameraLooksLikeSixteenTaps) {
  const fs::path path = write_path(R"({"normalized": true, "keyframes": [
    {"time": 0, "eye": [0.5, 0.6, 1.6], "target": [0.1, -0.2, 0.2]}, {"time": 1, "eye": [0.5, 0.6, 1.6], "target": [0.1, -0.2, 0.2]}]})");
  const std::string common = "--no-edge-blur --shadow-map-size 512 --camera-path " + path.string() + " ";
  const Image8 sixteen = shadow_view(common + "--frames 1 --pcf 16", "sixteen");
  const Image8 four = shadow_view(common + "--frames 1 --pcf 4", "four");
  const Image8 amortized = shadow_view(common + "--frames 20 --amortized", "amortized");
  ASSERT_FALSE(sixteen.empty() || four.empty() || amortized.empty());
  const double mad_four = mean_absolute_difference(four, sixteen);
  const double mad_amortized = mean_absolute_difference(amortized, sixteen);
  std::printf("shadow view vs 16-tap: 4-tap %.4f, amortized 4-tap %.4f\n", mad_four, mad_amortized);
  EXPECT_LT(mad_amortized, mad_four);
  EXPECT_LE(mad_amortized, 0.02);
}

// A mesh the shadow code was not tuned on, under the sample's default headless
// turntable (a full turn over the run: 9 degrees a frame) at its default size and
// settings: after 40 frames the amortized shadow view is closer to 16-tap than plain
// 4-tap is. (The cache used to lose this: 0.0020 against plain 4-tap's 0.0004.)
TEST_F(ShadowsSample, AmortizedTurntableIsCloserToSixteenTapsThanFourTaps) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const std::string common = kBunny.string() + " --frames 40 ";
  const Image8 sixteen = shadow_view(common + "--pcf 16", "sixteen", "1280x720");
  const Image8 four = shadow_view(common + "--pcf 4", "four", "1280x720");
  const Image8 amortized = shadow_view(common + "--amortized", "amortized", "1280x720");
  ASSERT_FALSE(sixteen.empty() || four.empty() || amortized.empty());
  const double mad_four = mean_absolute_difference(four, sixteen);
  const double mad_amortized = mean_absolute_difference(amortized, sixteen);
  std::printf("turntable, shadow view vs 16-tap: 4-tap %.5f, amortized 4-tap %.5f\n", mad_four, mad_amortized);
  RecordProperty("mad_plain_4", std::to_string(mad_four));
  RecordProperty("mad_amortized_4", std::to_string(mad_amortized));
  EXPECT_LT(mad_amortized, mad_four);
}

TEST_F(ShadowsSample, MeshOnTheGroundCastsItsShadow) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const Grey without = classify(shadow_view("", "without"));
  const Grey with = classify(shadow_view(kBunny.string(), "with"));
  EXPECT_GT(with.black, without.black + 100);
}

TEST_F(ShadowsSample, BadInputIsOneLine) {
  sample_test::expect_one_line_error(sample("--size 64x64 " + (dir_ / "missing.off").string()), "missing.off");
  sample_test::expect_one_line_error(sample("--size 64x64 --amortized --pcf 16"), "--pcf 16");
}

}  // namespace
