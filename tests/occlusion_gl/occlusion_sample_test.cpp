// occlusion_sample end to end, headless: culled images against unculled ones
// (static camera: equal; along the walk: at most 0.1% wrong pixels per frame),
// the triangle saving inside the colonnade, no CPU wait on a query ever, the
// probes debug view, a user mesh and bad input.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kWalk = fs::path(ICTINUS_SOURCE_DIR) / "samples/occlusion/walk.json";
const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

class OcclusionSampleTest : public sample_test::SampleTest {
 protected:
  sample_test::SampleRun sample(const std::string& args) const { return run(SAMPLE_EXE, args); }

  // Runs the sample capturing every frame (the read-back makes each frame's
  // query results available by the next frame) and returns its stats.
  nlohmann::json walk(const std::string& name, const std::string& args) const {
    const sample_test::SampleRun r =
        sample(args + " --capture " + (dir_ / name).string() + "/ --stats " + (dir_ / (name + ".json")).string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "") << "a clean run logs no GL error or warning";
    return nlohmann::json::parse(sample_test::slurp(dir_ / (name + ".json")));
  }
  Image8 frame(const std::string& name, int i) const {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%04d.png", i);
    auto image = load_image_8bit(dir_ / name / file);
    EXPECT_TRUE(image.ok()) << (dir_ / name / file);
    return image.ok() ? std::move(*image) : Image8{};
  }
};

// Pixels whose colour differs in any channel.
std::size_t wrong_pixels(const Image8& a, const Image8& b) {
  std::size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      n += a.at(x, y, 0) != b.at(x, y, 0) || a.at(x, y, 1) != b.at(x, y, 1) || a.at(x, y, 2) != b.at(x, y, 2);
  return n;
}

void expect_no_query_waits(const nlohmann::json& stats) {
  for (const auto& f : stats["frames"]) EXPECT_EQ(f["query_waits"].get<int>(), 0) << "frame " << f["frame"];
}

TEST_F(OcclusionSampleTest, StaticCameraImageEqualsUnculledExactly) {
  const fs::path path =
      write_path(R"({"keyframes": [{"time": 0, "eye": [0.5, 1.7, -20], "target": [-1, 1.6, -30], "fov_y_deg": 60}]})");
  const std::string common = "--size 240x160 --frames 4 --camera-path " + path.string();
  const nlohmann::json culled = walk("culled", common);
  const nlohmann::json full = walk("full", common + " --no-occlusion");
  for (int i = 0; i < 4; ++i) {
    const Image8 a = frame("culled", i), b = frame("full", i);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(wrong_pixels(a, b), 0u) << "frame " << i;
  }
  // And culling did happen from the second frame on (first frame: all visible, no result yet).
  EXPECT_EQ(culled["frames"][0]["clusters_drawn"], full["frames"][0]["clusters_drawn"]);
  for (int i = 1; i < 4; ++i) {
    EXPECT_LT(culled["frames"][i]["clusters_drawn"].get<int>(), full["frames"][i]["clusters_drawn"].get<int>() / 2)
        << "frame " << i;
    EXPECT_GT(culled["frames"][i]["probes_drawn"].get<int>(), 0);
  }
  expect_no_query_waits(culled);
}

// Along the walk, per frame: at most 0.1% of the pixels differ from the unculled
// image, and inside the colonnade at least 3x fewer triangles are submitted. The
// same walk with the talk's scheme as is (each cluster's own draw queried, probes
// not grown) misses pixels where columns uncover what they hid: the walk does test
// disocclusion, and the defaults (grown probes for every cluster) are what fix it.
TEST_F(OcclusionSampleTest, WalkHasAtMostOnePermilleWrongPixelsAndThreeTimesFewerTriangles) {
  // The default path (walk.json) at its own 30 frames per second: 15.5 s, 466 frames.
  constexpr int kFrames = 466;
  const std::string common = "--size 384x216";
  const nlohmann::json culled = walk("culled", common);
  const nlohmann::json full = walk("full", common + " --no-occlusion");
  const nlohmann::json talk = walk("talk", common + " --talk-queries --probe-margin 0 --motion-margin 0");
  ASSERT_EQ(culled["frames"].size(), std::size_t(kFrames));
  double worst = 0.0, talk_worst = 0.0;
  double culled_inside = 0.0, full_inside = 0.0;
  int inside_frames = 0;
  for (int i = 0; i < kFrames; ++i) {
    const Image8 a = frame("culled", i), b = frame("full", i), t = frame("talk", i);
    const double pixels = double(a.width * a.height);
    const double fraction = double(wrong_pixels(a, b)) / pixels;
    worst = std::max(worst, fraction);
    talk_worst = std::max(talk_worst, double(wrong_pixels(t, b)) / pixels);
    EXPECT_LE(fraction, 0.001) << "frame " << i;
    if (culled["frames"][i]["inside_colonnade"].get<bool>()) {
      culled_inside += culled["frames"][i]["triangles"].get<double>();
      full_inside += full["frames"][i]["triangles"].get<double>();
      ++inside_frames;
    }
  }
  std::printf("worst wrong-pixel fraction per frame: %.4f%% (talk's scheme as is: %.4f%%)\n", 100.0 * worst,
              100.0 * talk_worst);
  EXPECT_GT(talk_worst, 0.001) << "the walk uncovers hidden clusters";
  ASSERT_GT(inside_frames, kFrames / 2) << "the walk goes through the colonnade";
  const double ratio = full_inside / culled_inside;
  std::printf("triangles inside the colonnade, unculled / culled: %.2f over %d frames\n", ratio, inside_frames);
  EXPECT_GE(ratio, 3.0);
  expect_no_query_waits(culled);
  expect_no_query_waits(full);
  expect_no_query_waits(talk);
}

TEST_F(OcclusionSampleTest, NoQueryWaitWithoutCaptureEither) {
  // No read-back: results arrive late, the frame goes on with the previous state.
  const fs::path stats = dir_ / "stats.json";
  const sample_test::SampleRun r = sample("--size 160x90 --frames 40 --stats " + stats.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json doc = nlohmann::json::parse(sample_test::slurp(stats));
  ASSERT_EQ(doc["frames"].size(), 40u);
  expect_no_query_waits(doc);
  int probes = 0;
  for (const auto& f : doc["frames"]) probes += f["probes_drawn"].get<int>();
  EXPECT_GT(probes, 0) << "late results still lead to culling";
}

TEST_F(OcclusionSampleTest, ProbesViewHighlightsActiveProbes) {
  const fs::path path =
      write_path(R"({"keyframes": [{"time": 0, "eye": [0.5, 1.7, -20], "target": [-1, 1.6, -30], "fov_y_deg": 60}]})");
  const std::string common = "--size 240x160 --frames 3 --camera-path " + path.string();
  walk("plain", common);
  walk("probes", common + " --debug-view probes");
  const Image8 plain = frame("plain", 2), probes = frame("probes", 2);
  std::size_t highlighted = 0;  // the active colour (1, 0.85, 0.1)
  for (int y = 0; y < probes.height; ++y)
    for (int x = 0; x < probes.width; ++x)
      highlighted += probes.at(x, y, 0) == 255 && probes.at(x, y, 1) == 217 && probes.at(x, y, 2) == 26;
  EXPECT_GT(highlighted, 20u);
  EXPECT_GT(wrong_pixels(plain, probes), highlighted);  // inactive boxes drawn too
}

TEST_F(OcclusionSampleTest, MeshBehindTheWallsIsCulledToo) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const fs::path path =
      write_path(R"({"keyframes": [{"time": 0, "eye": [0.5, 1.7, -20], "target": [-1, 1.6, -30], "fov_y_deg": 60}]})");
  const std::string common = "--size 160x120 --frames 3 --camera-path " + path.string() + " " + kBunny.string();
  const nlohmann::json culled = walk("culled", common);
  const nlohmann::json full = walk("full", common + " --no-occlusion");
  EXPECT_EQ(wrong_pixels(frame("culled", 2), frame("full", 2)), 0u);
  EXPECT_GT(full["frames"][2]["triangles"].get<double>(), 3.0 * culled["frames"][2]["triangles"].get<double>());
}

TEST_F(OcclusionSampleTest, BadInputFailsWithOneLineNamingIt) {
  sample_test::expect_one_line_error(sample("/no/such/mesh.ply"), "/no/such/mesh.ply");
  sample_test::expect_one_line_error(sample("--debug-view sideways"), "sideways");
}

}  // namespace
