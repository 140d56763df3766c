// parthenon_demo end to end, headless, on a small generated Parthenon: the
// progressive buffers match the brute-force baseline's image while drawing fewer
// triangles, occlusion culling hides clusters without changing the image, the time
// of day moves the sun and the light, budgets hold, the statues' lighting fades on the
// statues only, instances stand on the rock, the land around fades into the haze,
// bad options give one clear error.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#define XXH_INLINE_ALL
#include <xxhash.h>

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
    const nlohmann::json doc = nlohmann::json::parse(sample_test::slurp(stats));
    result.frames = doc["frames"];
    // Every run of every mode: a GL error is a bug (and its cost would be timed).
    EXPECT_EQ(doc["summary"]["gl_errors"].get<std::uint64_t>(), 0u) << args << "\n" << r.err;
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

double mean_luma(const Image8& a) {
  double sum = 0.0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) sum += 0.2126 * a.at(x, y, 0) + 0.7152 * a.at(x, y, 1) + 0.0722 * a.at(x, y, 2);
  return sum / (a.width * a.height);
}

// The demo's packages must not change when the code that prepares them is
// reorganized: XXH64 of the scene (textured and not) and the statue package,
// prepared into a fresh cache by this build, against those of the release before
// the SDK was split into tiers (commit 872733e, same Debian 12 toolchain),
// re-baselined for package version 3, whose files for these +Y-up inputs differ
// only in the header's version field and checksum, and for the simplifier that
// re-costs each collapse's neighbourhood at once, which takes a few other
// collapses, and the textured one for the stretch optimizer that keeps every vertex
// inside its chart's outline (golden_package_test.cpp).
TEST_F(ParthenonDemo, PreparedPackagesAreByteIdenticalToTheReleaseBefore) {
  const fs::path cache = dir_ / "fresh_cache";
  fs::remove_all(cache);
  const std::string scene =
      "--triangles 120000 --cluster-triangles 1024 --cache " + cache.string() + " --frames 1 --size 64x36";
  for (const std::string extra : {"", " --no-textures"}) {
    const auto r = run(SAMPLE_EXE, scene + extra);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto xxh64 = [](const fs::path& p) {
    const std::string bytes = sample_test::slurp(p);
    return XXH64(bytes.data(), bytes.size(), 0);
  };
  EXPECT_EQ(xxh64(cache / "parthenon_120000_seed1_c1024_r500_t100_v3/scene.ipb"), 0xe953c51cdf962c89ull);
  EXPECT_EQ(xxh64(cache / "parthenon_120000_seed1_c1024_r500_v1/scene.ipb"), 0x7d13b3abaf016522ull);
  const fs::path statue = cache / "statue_ChineseDragon-10kv_465x199x120_v1/statue.ipb";
  if (fs::exists(statue)) {
    EXPECT_EQ(xxh64(statue), 0x7d1aeef1f0133fb5ull);
  }
  fs::remove_all(cache);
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
    EXPECT_GE(psnr_rgb(fast.images[i], brute.images[i]), 30.0) << "frame " << i;
    fast_triangles += fast.frames[i]["triangles"].get<std::uint64_t>();
    brute_triangles += brute.frames[i]["triangles"].get<std::uint64_t>();
    EXPECT_TRUE(brute.frames[i]["brute_force"].get<bool>());
  }
  EXPECT_LT(double(fast_triangles), 0.8 * double(brute_triangles));
}

// The scene's baked textures at their texture LOD (each buffer's own level blended
// towards the coarser one by the geomorph weight) against the baseline's LOD 0
// textures mip-mapped by the hardware, albedo alone (unlit), from the overview down
// to the steps (texels magnified there): the same picture. And the bake carries the
// material: its albedo is the procedural marble's in the mean.
TEST_F(ParthenonDemo, BakedTexturesAtTheirTextureLodMatchTheFullResolutionTextures) {
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [70, 30, 95], "target": [0, 6, 0]},
                                              {"time": 1, "eye": [22, 2.5, 34], "target": [8, 1, 8]}]})");
  // The bands where LOD 0's edges span one pixel (at two, the overview's PSNR is 37 dB).
  const std::string common = "--time-of-day 10:00 --pixel-error 1 --debug-view albedo --camera-path " + path.string();
  const Result fast = demo(common, 4), brute = demo(common + " --brute-force", 4),
               procedural = demo(common + " --no-textures", 4);
  ASSERT_EQ(fast.images.size(), 4u);
  ASSERT_EQ(brute.images.size(), 4u);
  ASSERT_EQ(procedural.images.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(fast.frames[i]["textured"].get<bool>());
    EXPECT_TRUE(brute.frames[i]["textured"].get<bool>());
    EXPECT_FALSE(procedural.frames[i]["textured"].get<bool>());
    EXPECT_GE(psnr_rgb(fast.images[i], brute.images[i]), 40.0) << "frame " << i;
    EXPECT_NEAR(mean_luma(fast.images[i]), mean_luma(procedural.images[i]), 0.1 * mean_luma(procedural.images[i]))
        << "frame " << i;
  }
}

TEST_F(ParthenonDemo, OcclusionCullingHidesClustersWithoutChangingTheImage) {
  // Inside the cella looking at its west cross wall, most of the temple behind it;
  // then out of the east door in jumps of 4 m, uncovering what the wall hid.
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [0, 1.7, 12], "target": [0, 3, -30]},
                                              {"time": 0.3, "eye": [0.5, 1.7, 11], "target": [0.5, 3, -30]},
                                              {"time": 1, "eye": [0, 4, 30], "target": [0, 3, -30]}]})");
  const std::string common = "--time-of-day 11:00 --no-auto-lod --camera-path " + path.string();
  const Result culled = demo(common, 6), all = demo(common + " --no-occlusion", 6);
  ASSERT_EQ(culled.images.size(), 6u);
  ASSERT_EQ(all.images.size(), 6u);
  std::uint32_t hidden = 0, second_pass = 0;
  std::uint64_t culled_triangles = 0, all_triangles = 0;
  for (int i = 0; i < 6; ++i) {
    hidden += culled.frames[i]["occlusion_hidden"].get<std::uint32_t>();
    second_pass += i > 0 ? culled.frames[i]["occlusion_second_pass"].get<std::uint32_t>() : 0;
    culled_triangles += culled.frames[i]["triangles"].get<std::uint64_t>();
    all_triangles += all.frames[i]["triangles"].get<std::uint64_t>();
    EXPECT_EQ(all.frames[i]["occlusion_hidden"].get<std::uint32_t>(), 0u);
    EXPECT_GE(psnr_rgb(culled.images[i], all.images[i]), 40.0) << "frame " << i;
    // No hole: a missing cluster shows the sky or what is behind it, far off in colour.
    const Image8& image = all.images[i];
    EXPECT_LE(pixels_off_by_more_than(culled.images[i], image, 16), std::size_t(image.width * image.height) / 1000)
        << "frame " << i;
  }
  EXPECT_GT(hidden, 0u);
  EXPECT_GT(second_pass, 0u) << "moving out, the second pass draws what the first frames' pyramids hid";
  EXPECT_LT(culled_triangles, all_triangles);
}

// --visibility-buffer: the streamed scene (and statues) write a triangle id per pixel
// and the G-buffer is shaded from the ids, lit and in the LOD view: the frames shaded
// as drawn, within the rounding of the two interpolations, and no GL error.
TEST_F(ParthenonDemo, TheVisibilityBufferShadesTheFramesShadedAsDrawn) {
  for (const std::string view : {"", " --debug-view lod"}) {
    const std::string common = "--time-of-day 10:00 --settle" + view;
    const Result drawn = demo(common, 4), resolved = demo(common + " --visibility-buffer", 4);
    ASSERT_EQ(drawn.images.size(), 4u);
    ASSERT_EQ(resolved.images.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_GT(resolved.frames[i]["resolve_passes"].get<int>(), 0) << view;
      EXPECT_FALSE(drawn.frames[i].contains("resolve_passes")) << view;
      EXPECT_EQ(resolved.frames[i]["triangles"], drawn.frames[i]["triangles"]) << view << " frame " << i;
      EXPECT_GE(psnr_rgb(resolved.images[i], drawn.images[i]), 50.0) << view << " frame " << i;
      const Image8& image = drawn.images[i];
      EXPECT_LE(pixels_off_by_more_than(resolved.images[i], image, 16), std::size_t(image.width * image.height) / 10000)
          << view << " frame " << i;
    }
  }
}

// covered_pixels counts the pixels where geometry was drawn: all of them looking
// down into the temple, some but not all in the overview, where the sky shows.
// --pass-timer adds each pass's time; without it there is none.
TEST_F(ParthenonDemo, TheStatsCountCoveredPixelsAndTimeEachPass) {
  const fs::path down = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [0, 30, 0], "target": [0, 0, 1]},
                                              {"time": 1, "eye": [2, 30, 4], "target": [2, 0, 5]}]})");
  const Result walled = demo("--time-of-day 11:00 --pass-timer --camera-path " + down.string(), 2);
  const Result overview = demo("--time-of-day 11:00 --brute-force", 1);
  ASSERT_EQ(walled.frames.size(), 2u);
  ASSERT_EQ(overview.frames.size(), 1u);
  const std::uint64_t pixels = 256 * 144;
  for (const auto& f : walled.frames) {
    EXPECT_EQ(f["covered_pixels"].get<std::uint64_t>(), pixels);
    for (const char* pass : {"streaming", "shadow_map", "gbuffer", "shadow_resolve", "lighting"}) {
      ASSERT_TRUE(f["pass_ms"].contains(pass)) << pass;
      EXPECT_GE(f["pass_ms"][pass].get<double>(), 0.0) << pass;
    }
    EXPECT_GT(f["pass_ms"]["gbuffer"].get<double>(), 0.0);
  }
  const std::uint64_t covered = overview.frames[0]["covered_pixels"].get<std::uint64_t>();
  EXPECT_GT(covered, pixels / 10);
  EXPECT_LT(covered, pixels * 9 / 10);
  EXPECT_FALSE(overview.frames[0].contains("pass_ms"));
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
  EXPECT_LT(psnr_rgb(many.images[1], few.images[1]), 30.0) << "and seen";
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --instances 4 --no-statues"), "--instances 4");
}

// Far out on the plain, looking level at the rock: below the horizon, where no
// geometry is, the land around (a plane at the rock's foot) under the sky light.
// Without haze and cloud shadows it is one colour; with haze it fades from that
// colour near the eye toward the sky's haze far away; the sky above is untouched.
TEST_F(ParthenonDemo, TheLandAroundTheRockFadesIntoTheHaze) {
  const fs::path path = write_path(
      R"({"normalized": false, "keyframes": [{"time": 0, "eye": [0, 5, 600], "target": [0, 5, 0], "fov_y_deg": 45},
                                              {"time": 1, "eye": [0, 5, 600], "target": [0, 5, 0], "fov_y_deg": 45}]})");
  const std::string common = "--time-of-day 12:00 --no-auto-lod --no-clouds --camera-path " + path.string();
  const Result clear = demo(common + " --no-haze", 1), hazy = demo(common, 1);
  ASSERT_EQ(clear.images.size(), 1u);
  ASSERT_EQ(hazy.images.size(), 1u);
  const Image8 &a = clear.images[0], &b = hazy.images[0];
  const int w = a.width, h = a.height;  // 256 x 144: the horizon is row 72 (PNG rows top down)
  auto luma = [](const Image8& img, int x, int y) {
    return 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
  };
  // The sky: the same with and without haze.
  std::size_t sky_changed = 0;
  for (int y = 0; y < h / 4; ++y)
    for (int x = 0; x < w; ++x) sky_changed += std::abs(luma(a, x, y) - luma(b, x, y)) > 2.0;
  EXPECT_EQ(sky_changed, 0u);
  // The plain, left and right of the rock (which spans about +-12 degrees): without
  // haze one colour from just below the horizon (kilometres away) to the bottom.
  double clear_min = 255.0, clear_max = 0.0, far = 0.0, near = 0.0, clear_mean = 0.0;
  int far_n = 0, near_n = 0, clear_n = 0;
  for (int y = h / 2 + 3; y < h; ++y)
    for (int x : {4, 20, 40, w - 41, w - 21, w - 5}) {
      const double l = luma(a, x, y);
      clear_min = std::min(clear_min, l);
      clear_max = std::max(clear_max, l);
      clear_mean += l, ++clear_n;
      if (y < h / 2 + 6) far += luma(b, x, y), ++far_n;
      if (y >= h - 8) near += luma(b, x, y), ++near_n;
    }
  clear_mean /= clear_n;
  far /= far_n;
  near /= near_n;
  EXPECT_LE(clear_max - clear_min, 3.0) << "an unhazed plain in full sun is one colour";
  EXPECT_LT(std::abs(near - clear_mean), std::abs(far - clear_mean)) << "haze grows with distance";
  EXPECT_GT(std::abs(far - clear_mean), 8.0) << "kilometres away the plain is hazed";
}

TEST_F(ParthenonDemo, BadOptionsGiveOneClearError) {
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --time-of-day 25:00"), "--time-of-day 25:00");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " --time-of-day 05:00"), "--time-of-day 05:00");
  sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " " + (dir_ / "missing.ipb").string()), "missing.ipb");
  // Numbers out of range, NaN and infinity: refused before anything is prepared.
  for (const std::string option : {"--video-budget -5", "--system-budget nan", "--upload-budget 0", "--target-ms inf",
                                   "--pixel-error -1", "--exposure nan"})
    sample_test::expect_one_line_error(run(SAMPLE_EXE, kScene + " " + option), option.substr(0, option.find(' ')));
}

}  // namespace
