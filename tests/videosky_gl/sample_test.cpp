// videosky_sample end to end, headless, on its generated default day: the sky is
// drawn behind the scene, it moves with time (clouds advect) without pops, the
// optic flow changes the in-between frames (not the whole-frame ones), the debug views differ, and bad
// input gives one line naming the file.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

class VideoskySample : public sample_test::SampleTest {
 protected:
  sample_test::SampleRun sample(const std::string& args) const {
    // One cache folder for these tests in the build tree: the default day is generated
    // into it once (the sample renames it into place, so parallel runs are safe).
    return run("XDG_CACHE_HOME=" + (fs::path(ICTINUS_BINARY_DIR) / "videosky_sample_cache").string() + " " +
                   std::string(SAMPLE_EXE),
               args);
  }
  Image8 image(const fs::path& p) const {
    auto i = load_image_8bit(p);
    EXPECT_TRUE(i.ok()) << p;
    return i.ok() ? *i : Image8();
  }
};

// Mean absolute difference of two images over rows [y0, y1).
double difference(const Image8& a, const Image8& b, int y0, int y1) {
  double sum = 0.0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a.at(x, y, c)) - int(b.at(x, y, c)));
  return sum / (double(y1 - y0) * a.width * 3);
}

}  // namespace

TEST_F(VideoskySample, SkyMovesSmoothlyAndFlowChangesTheInBetweenFrames) {
  const fs::path stats = dir_ / "stats.json";
  // A fixed camera, so only the sky changes between frames.
  const fs::path path = write_path(R"({"normalized": false, "keyframes": [
    {"time": 0, "eye": [4.2, 1.1, 3.2], "target": [-0.6, 1.9, -0.4], "fov_y_deg": 70},
    {"time": 10, "eye": [4.2, 1.1, 3.2], "target": [-0.6, 1.9, -0.4], "fov_y_deg": 70}]})");
  const std::string common = "--size 160x120 --camera-path " + path.string() + " ";
  auto r = sample(common + "--frames 8 --speed 15 --time 1 --capture " + (dir_ / "flow").string() + "/ --stats " +
                  stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(sample_test::slurp(stats));
  ASSERT_EQ(j["frames"].size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_TRUE(j["frames"][i]["sky_ready"].get<bool>());
    // 15 input frames per second at 30 frames per second: half a frame per frame.
    EXPECT_NEAR(j["frames"][i]["sky_time"].get<double>(), 1.0 + 0.5 * double(i), 1e-5);
  }
  const Image8 first = image(dir_ / "flow/frame_0000.png"), last = image(dir_ / "flow/frame_0007.png");
  ASSERT_EQ(first.width, 160);
  // The sky (top third) moved over the 3.5 input frames, and smoothly: no step
  // between consecutive rendered frames is more than half of the whole change.
  const double sky_change = difference(first, last, 0, 40);
  EXPECT_GT(sky_change, 1.0);
  for (int i = 0; i + 1 < 8; ++i) {
    char a[32], b[32];
    std::snprintf(a, sizeof a, "flow/frame_%04d.png", i);
    std::snprintf(b, sizeof b, "flow/frame_%04d.png", i + 1);
    EXPECT_LT(difference(image(dir_ / a), image(dir_ / b), 0, 40), 0.5 * sky_change) << i;
  }
  // The sky was drawn behind the scene: the top rows are a daylight sky, far
  // brighter than the samples' clear colour (18, 20, 26).
  double top = 0.0;
  for (int x = 0; x < first.width; ++x)
    for (int c = 0; c < 3; ++c) top += first.at(x, 2, c) / (3.0 * first.width);
  EXPECT_GT(top, 80.0);

  // Same times without the flow: the in-between frames differ, the whole-frame ones do not.
  r = sample(common + "--frames 8 --speed 15 --time 1 --no-flow --capture " + (dir_ / "lerp").string() + "/");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(difference(image(dir_ / "flow/frame_0000.png"), image(dir_ / "lerp/frame_0000.png"), 0, 120), 0.05);
  EXPECT_GT(difference(image(dir_ / "flow/frame_0001.png"), image(dir_ / "lerp/frame_0001.png"), 0, 60), 0.05);
}

TEST_F(VideoskySample, DebugViewsShowFlowAndReducedFrames) {
  const std::string common = "--size 96x64 --frames 1 --time 2.5 ";
  ASSERT_EQ(sample(common + "--capture " + (dir_ / "hdr.png").string()).exit_code, 0);
  ASSERT_EQ(sample(common + "--debug-view flow --capture " + (dir_ / "flow.png").string()).exit_code, 0);
  ASSERT_EQ(sample(common + "--debug-view reduced --capture " + (dir_ / "reduced.png").string()).exit_code, 0);
  const Image8 hdr = image(dir_ / "hdr.png"), flow = image(dir_ / "flow.png"), reduced = image(dir_ / "reduced.png");
  EXPECT_GT(difference(hdr, flow, 0, 20), 5.0);
  EXPECT_GT(difference(hdr, reduced, 0, 20), 5.0);
  // The flow view encodes (du, dv) around mid-gray: the wind blows east, so red > 128 somewhere.
  int red = 0;
  for (int x = 0; x < flow.width; ++x) red = std::max(red, int(flow.at(x, 2, 0)));
  EXPECT_GT(red, 128);
}

TEST_F(VideoskySample, BadInputIsOneLineNamingTheFile) {
  sample_test::expect_one_line_error(sample("--frames 1 " + (dir_ / "nothing.isky").string()), "nothing.isky");
  std::ofstream(dir_ / "junk.isky") << "this is not a sidecar";
  sample_test::expect_one_line_error(sample("--frames 1 " + (dir_ / "junk.isky").string()), "junk.isky");
  // NaN once stalled every frame for 10 s and exited 0.
  for (const std::string option : {"--time nan", "--speed nan", "--speed inf", "--exposure 0"})
    sample_test::expect_one_line_error(sample("--frames 1 " + option), option.substr(0, option.find(' ')));
}
