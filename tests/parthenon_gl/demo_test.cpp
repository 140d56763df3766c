// parthenon_demo end to end, headless, on a small generated Parthenon: the
// progressive buffers match the brute-force baseline's image while drawing fewer
// triangles, occlusion queries hide clusters without changing the image, the time
// of day moves the sun and the light, budgets hold, the statues' lighting fades on the
// statues only, instances stand on the rock, bad options give one clear error.
#include <ictinus/core/image.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

// Small enough for CI; clusters small enough that several LODs are in view.
const std::string kScene = "--triangles 120000 --cluster-triangles 1024 --cache " PARTHENON_TEST_CACHE;

class ParthenonDemo : public sample_test::SampleTest {
 protected:
  struct Result {
    nlohmann::json frames;
    std::vector<Image8> images;
  };
  Result demo(const std::string& args, int frames) {
    const fs::path stats = dir_ / "stats.json", images = dir_ / "frames";
    fs::remove_all(images);
    const auto r = run(SAMPLE_EXE, kScene + " --size 256x144 --frames " + std::to_string(frames) + " --stats " +
                                       stats.string() + " --capture " + images.string() + "/ " + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Result result;
    if (r.exit_code != 0) return result;
    result.frames = nlohmann::json::parse(sample_test::slurp(stats))["frames"];
    for (int i = 0; i < frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", i);
      auto image = load_image_8bit(images / name);
      EXPECT_TRUE(image) << name;
      if (image) result.images.push_back(std::move(*image));
    }
    return result;
  }
};

// PSNR of the RGB channels, an independent reference: 10 log10(255^2 / MSE).
double psnr(const Image8& a, const Image8& b) {
  double sum = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
        sum += d * d;
      }
  const double mse = sum / (3.0 * a.width * a.height);
  return mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

double mean_luma(const Image8& a) {
  double sum = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) sum += 0.2126 * a.at(x, y, 0) + 0.7152 * a.at(x, y, 1) + 0.0722 * a.at(x, y, 2);
  return sum / (a.width * a.height);
}

TEST_F(ParthenonDemo, ProgressiveBuffersMatchTheBruteForceImageWithFewerTriangles) {
  // The flythrough at one time of day; shadows off, so the comparison is of the
  // geometry and its shading (the two share the shadow casters anyway).
  const std::string common = "--time-of-day 10:00 --no-shadows --no-auto-lod";
  const Result fast = demo(common, 5), brute = demo(common + " --brute-force", 5);
  ASSERT_EQ(fast.images.size(), 5u);
  ASSERT_EQ(brute.images.size(), 5u);
  std::uint64_t fast_triangles = 0, brute_triangles = 0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_GE(psnr(fast.images[i], brute.images[i]), 30.0) << "frame " << i;
    fast_triangles += fast.frames[i]["triangles"].get<std::uint64_t>();
    brute_triangles += brute.frames[i]["triangles"].get<std::uint64_t>();
    EXPECT_TRUE(brute.frames[i]["brute_force"].get<bool>());
  }
  EXPECT_LT(double(fast_triangles), 0.8 * double(brute_triangles));
}

TEST_F(ParthenonDemo, OcclusionQueriesHideClustersWithoutChangingTheImage) {
  // Inside the cella looking at its west cross wall: most of the temple is behind it.
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [0, 1.7, 12], "target": [0, 3, -30]},
                                              {"time": 1, "eye": [0.5, 1.7, 11], "target": [0.5, 3, -30]}]})");
  const std::string common = "--time-of-day 11:00 --no-auto-lod --camera-path " + path.string();
  // This small scene's clusters are all lighter than the default's probe threshold: query them all.
  const Result culled = demo(common + " --occlusion-min-triangles 0", 6), all = demo(common + " --no-occlusion", 6);
  ASSERT_EQ(culled.images.size(), 6u);
  ASSERT_EQ(all.images.size(), 6u);
  std::uint32_t hidden = 0;
  std::uint64_t culled_triangles = 0, all_triangles = 0;
  for (int i = 1; i < 6; ++i) {  // frame 0 draws everything: no query result exists yet
    hidden += culled.frames[i]["occlusion_hidden"].get<std::uint32_t>();
    culled_triangles += culled.frames[i]["triangles"].get<std::uint64_t>();
    all_triangles += all.frames[i]["triangles"].get<std::uint64_t>();
    EXPECT_GE(psnr(culled.images[i], all.images[i]), 40.0) << "frame " << i;
  }
  EXPECT_GT(hidden, 0u);
  EXPECT_LT(culled_triangles, all_triangles);
}

TEST_F(ParthenonDemo, TheTimeOfDayMovesTheSunAndTheLight) {
  const Result morning = demo("--time-of-day 06:30", 1), noon = demo("--time-of-day 12:00", 1);
  ASSERT_EQ(morning.images.size(), 1u);
  ASSERT_EQ(noon.images.size(), 1u);
  const float morning_y = morning.frames[0]["sun_direction"][1].get<float>();
  const float noon_y = noon.frames[0]["sun_direction"][1].get<float>();
  EXPECT_GT(noon_y, morning_y + 0.4f) << "Athens in June: the sun near 75 degrees at noon, low at 06:30";
  EXPECT_EQ(noon.frames[0]["time_of_day"], "12:00");
  EXPECT_GT(mean_luma(noon.images[0]), mean_luma(morning.images[0]));
}

TEST_F(ParthenonDemo, StreamingStaysWithinItsBudgets) {
  const Result r = demo("--system-budget 3 --video-budget 2", 8);
  ASSERT_EQ(r.frames.size(), 8u);
  for (const auto& f : r.frames) {
    EXPECT_LE(f["system_bytes"].get<std::uint64_t>(), f["system_budget"].get<std::uint64_t>()) << f["frame"];
    EXPECT_LE(f["video_bytes"].get<std::uint64_t>(), f["video_budget"].get<std::uint64_t>()) << f["frame"];
    EXPECT_GT(f["triangles"].get<std::uint64_t>(), 0u) << "never a hole: the CBH draws what is not resident";
  }
}

// The statue mesh scripts/setup.sh fetches.
const fs::path kStatue = fs::path(ICTINUS_DATA_DIR) / "meshes/ChineseDragon-10kv.off";
bool have_statue_mesh() { return fs::exists(kStatue); }

// Pixels where two images differ by more than `tolerance` in some channel.
std::vector<bool> differing(const Image8& a, const Image8& b, int tolerance = 2) {
  std::vector<bool> d(std::size_t(a.width) * std::size_t(a.height), false);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(a.at(x, y, c)) - int(b.at(x, y, c))) > tolerance) d[std::size_t(y * a.width + x)] = true;
  return d;
}

TEST_F(ParthenonDemo, StatuesOnThePedimentCrossFadeTheirLightingOnly) {
  if (!have_statue_mesh()) GTEST_SKIP() << "no ChineseDragon-10kv.off: run scripts/setup.sh";
  // In front of the east pediment, its three statues in view.
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [6, 13, 50], "target": [0, 14.2, 34.75]},
                                              {"time": 1, "eye": [5, 13, 50], "target": [0, 14.2, 34.75]}]})");
  const std::string common =
      "--time-of-day 10:00 --no-auto-lod --statue " + kStatue.string() + " --camera-path " + path.string();
  const Result museum = demo(common + " --statue-fade 0", 1), pediment = demo(common + " --statue-fade 1", 1),
               none = demo(common + " --no-statues", 1);
  ASSERT_EQ(museum.images.size(), 1u);
  ASSERT_EQ(pediment.images.size(), 1u);
  ASSERT_EQ(none.images.size(), 1u);
  EXPECT_EQ(museum.frames[0]["statues"].get<int>(), 6) << "three on each pediment";
  EXPECT_EQ(none.frames[0]["statues"].get<int>(), 0);
  // The statues are where the images with and without them differ (with their
  // shadows); the fade changes pixels there and nowhere else.
  const std::vector<bool> statues = differing(museum.images[0], none.images[0]);
  const std::vector<bool> fade = differing(museum.images[0], pediment.images[0]);
  std::size_t statue_pixels = 0, faded = 0, faded_elsewhere = 0;
  for (std::size_t i = 0; i < fade.size(); ++i) {
    statue_pixels += statues[i];
    faded += fade[i];
    faded_elsewhere += fade[i] && !statues[i];
  }
  EXPECT_GT(statue_pixels, 200u);
  EXPECT_GT(faded, statue_pixels / 4) << "the two lighting conditions differ on the statues";
  EXPECT_EQ(faded_elsewhere, 0u) << "the fade touches the statues only";
}

TEST_F(ParthenonDemo, InstancesPutStatuesOnTheRockWithSharedResidency) {
  if (!have_statue_mesh()) GTEST_SKIP() << "no ChineseDragon-10kv.off: run scripts/setup.sh";
  // From the south-west over the plateau west of the temple, where the instances stand first.
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [-20, 8, -75], "target": [0, 0, -50]},
                                              {"time": 1, "eye": [-19, 8, -75], "target": [0, 0, -50]}]})");
  const std::string common =
      "--time-of-day 10:00 --no-auto-lod --statue " + kStatue.string() + " --camera-path " + path.string();
  const Result many = demo(common + " --instances 200", 2), few = demo(common, 2);
  ASSERT_EQ(many.frames.size(), 2u);
  ASSERT_EQ(few.frames.size(), 2u);
  EXPECT_EQ(many.frames[1]["statues"].get<int>(), 206);
  EXPECT_GT(many.frames[1]["triangles"].get<std::uint64_t>(), few.frames[1]["triangles"].get<std::uint64_t>() + 10000)
      << "the statues on the rock are drawn";
  EXPECT_LT(psnr(many.images[1], few.images[1]), 30.0) << "and seen";
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --instances 4 --no-statues"), "--instances 4");
}

TEST_F(ParthenonDemo, BadOptionsGiveOneClearError) {
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --time-of-day 25:00"), "--time-of-day 25:00");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --time-of-day 05:00"), "--time-of-day 05:00");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " " + (dir_ / "missing.ipb").string()), "missing.ipb");
}

}  // namespace
