// streaming_sample end to end, headless: budgets hold every frame, prefetching
// keeps a slow disk from ever leaving a cluster without its buffer (and not
// prefetching does not), a damaged chunk costs detail but never a hole, and
// automatic LOD control brings the wanted memory under the budget and stays;
// --textured streams the package's textures within the same budgets and shows them.
#include <ictinus/cbh/build.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../common/sample_runner.hpp"
#include "../pb_texture/textured_sphere.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <set>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

class StreamingSample : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    SampleTest::SetUp();
    package_ = dir_ / "bunny.ipb";
    auto mesh = load_mesh(kBunny);
    ASSERT_TRUE(mesh);
    auto pm = pb_geometry::build_progressive_mesh(*mesh, {.cluster_triangles = 1024});
    ASSERT_TRUE(pm);
    auto coarse = cbh::build_coarse_buffer(*pm);
    ASSERT_TRUE(coarse);
    ASSERT_TRUE(pipeline::write_package(package_, *pm, *coarse));
  }

  // The run's frames (--stats); `err`, when given, gets its stderr and a non-zero
  // exit is expected (a damaged package), else exit 0.
  nlohmann::json sample(const std::string& args, const fs::path& package, const std::string& capture = "",
                        std::string* err = nullptr) {
    const fs::path stats = dir_ / "stats.json";
    const auto r = run(SAMPLE_EXE, "--size 192x108 --instances 4 --stats " + stats.string() +
                                       (capture.empty() ? "" : " --capture " + (dir_ / capture).string() + "/") + " " +
                                       args + " " + package.string());
    if (err) {
      EXPECT_NE(r.exit_code, 0) << r.err;
      *err = r.err;
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return nlohmann::json::parse(sample_test::slurp(stats))["frames"];
  }

  fs::path package_;
};

TEST_F(StreamingSample, BudgetsHoldEveryFrame) {
  const auto frames = sample("--frames 120 --system-budget 2.5 --video-budget 1.5", package_);
  ASSERT_EQ(frames.size(), 120u);
  std::uint64_t peak_system = 0, peak_video = 0;
  for (const auto& f : frames) {
    EXPECT_LE(f["system_bytes"].get<std::uint64_t>(), f["system_budget"].get<std::uint64_t>()) << f["frame"];
    EXPECT_LE(f["video_bytes"].get<std::uint64_t>(), f["video_budget"].get<std::uint64_t>()) << f["frame"];
    peak_system = std::max(peak_system, f["system_bytes"].get<std::uint64_t>());
    peak_video = std::max(peak_video, f["video_bytes"].get<std::uint64_t>());
  }
  // The budgets bind: the residency ran close to them.
  EXPECT_GT(peak_system, 2'000'000u);
  EXPECT_GT(peak_video, 1'000'000u);
}

TEST_F(StreamingSample, PrefetchingHidesASlowDisk) {
  const std::string slow = "--frames 240 --pace-ms 16 --io-latency 2 ";
  std::uint64_t with = 0, without = 0;
  for (const auto& f : sample(slow, package_)) with += f["unavailable"].get<std::uint64_t>();
  for (const auto& f : sample(slow + "--no-prefetch", package_)) without += f["unavailable"].get<std::uint64_t>();
  std::printf("unavailable events along the path: %llu with prefetching, %llu without\n",
              static_cast<unsigned long long>(with), static_cast<unsigned long long>(without));
  EXPECT_EQ(with, 0u);
  EXPECT_GT(without, 0u);
}

TEST_F(StreamingSample, DamagedChunksCostDetailNotHoles) {
  // Flip one byte in the middle of every LOD 0 vertex chunk.
  auto package = streaming::Package::open(package_);
  ASSERT_TRUE(package);
  std::ifstream in(package_, std::ios::binary);
  std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
  for (const streaming::ChunkEntry& e : package->chunks())
    if (e.kind == streaming::ChunkKind::kFineVertices && e.lod == 0) bytes[e.offset + e.stored_bytes / 2] ^= 0x40;
  const fs::path damaged = dir_ / "damaged.ipb";
  std::ofstream(damaged, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));

  const auto good = sample("--frames 8", package_, "good");
  std::string err;
  const auto bad = sample("--frames 8", damaged, "bad", &err);
  std::uint64_t errors = 0;
  for (const auto& f : bad) errors += f["load_errors"].get<std::uint64_t>();
  EXPECT_GT(errors, 0u) << "the damaged chunks should fail to load";
  // Each failed chunk named once (file, chunk, problem), though the residency retries
  // it; then one line on what the run cost. Nothing blames the budgets.
  std::set<std::string> named;
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = err.find("streaming_sample: error: ", at)) != std::string::npos; ++at) {
    const std::string line = err.substr(at, err.find('\n', at) - at);
    EXPECT_NE(line.find("damaged.ipb: chunk "), std::string::npos) << line;
    EXPECT_NE(line.find("LOD 0, fine vertices): checksum mismatch"), std::string::npos) << line;
    named.insert(line);
    ++lines;
  }
  EXPECT_GT(lines, 0u) << err;
  EXPECT_EQ(named.size(), lines) << "a chunk reported twice:\n" << err;
  EXPECT_NE(err.find("buffers failed to load and were drawn coarser"), std::string::npos) << err;
  EXPECT_EQ(err.find("budgets"), std::string::npos) << err;
  for (int i = 0; i < 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    auto a = load_image_8bit(dir_ / "good" / name), b = load_image_8bit(dir_ / "bad" / name);
    ASSERT_TRUE(a && b);
    std::size_t covered_a = 0, covered_b = 0, background = 0;
    for (std::size_t p = 0; p < a->pixels.size(); p += 4) {
      const bool bg_a =
          a->pixels[p] == a->pixels[0] && a->pixels[p + 1] == a->pixels[1] && a->pixels[p + 2] == a->pixels[2];
      const bool bg_b =
          b->pixels[p] == a->pixels[0] && b->pixels[p + 1] == a->pixels[1] && b->pixels[p + 2] == a->pixels[2];
      covered_a += !bg_a;
      covered_b += !bg_b;
      background += bg_a;
    }
    ASSERT_GT(covered_a, 500u);
    // Coarser silhouettes, the same coverage: no hole where a cluster failed.
    EXPECT_NEAR(double(covered_b), double(covered_a), 0.03 * double(covered_a)) << "frame " << i;
  }
}

TEST_F(StreamingSample, AutomaticLodControlSettlesUnderTheBudget) {
  const auto frames = sample("--frames 200 --auto-lod --video-budget 1.2 --system-budget 100 --camera-path " +
                                 write_path(R"({"normalized": true, "keyframes": [
                                   {"time": 0, "eye": [0.2, 0.3, 1.2], "target": [0, 0, 0]}]})")
                                     .string(),
                             package_);
  ASSERT_EQ(frames.size(), 200u);
  const float k0 = frames[0]["lod_k"].get<float>(), k_end = frames[199]["lod_k"].get<float>();
  EXPECT_LT(k_end, k0) << "the bands should have shrunk to fit the video budget";
  // Settled: no change of direction in the second half.
  int reversals = 0;
  for (std::size_t i = 102; i < 200; ++i) {
    const float a = frames[i - 2]["lod_k"].get<float>(), b = frames[i - 1]["lod_k"].get<float>(),
                c = frames[i]["lod_k"].get<float>();
    reversals += (c - b) * (b - a) < 0.0f;
  }
  EXPECT_EQ(reversals, 0);
  EXPECT_LE(frames[199]["video_bytes"].get<std::uint64_t>(), frames[199]["video_budget"].get<std::uint64_t>());
}

// The textured sphere (marble, pb_texture's test scene) packed with its textures.
class TexturedStreamingSample : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    SampleTest::SetUp();
    const auto& sphere = pb_texture::atlas_testing::textured_sphere();
    ASSERT_TRUE(sphere.error.empty()) << sphere.error;
    auto coarse = cbh::build_coarse_buffer(sphere.pm);
    ASSERT_TRUE(coarse);
    ASSERT_TRUE(pipeline::write_package(dir_ / "plain.ipb", sphere.pm, *coarse));
    auto atlas = pb_texture::build_coarse_atlas(sphere.pm, sphere.textures);
    ASSERT_TRUE(atlas) << atlas.error().message;
    ASSERT_TRUE(pb_texture::rewrite_coarse_uvs(*atlas, *coarse));  // the CBH textured from the atlas
    ASSERT_TRUE(pipeline::write_package(dir_ / "textured.ipb", sphere.pm, *coarse, {},
                                        {&sphere.textures, &atlas->albedo, &atlas->normal}));
  }

  // Frames' stats, and the number of bluish pixels on the sphere (the marble's
  // grey-blue veins: blue over red by more than 4 of 255; the grey of the untextured
  // draw has blue = red) in the last frame's capture.
  std::pair<nlohmann::json, std::size_t> sample(const std::string& args, const std::string& package) {
    const fs::path stats = dir_ / "stats.json", capture = dir_ / (package + ".png");
    const auto r = run(SAMPLE_EXE, "--size 160x160 --frames 30 --stats " + stats.string() + " --capture " +
                                       capture.string() + " " + args + " " + (dir_ / (package + ".ipb")).string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::size_t bluish = 0;
    if (auto image = load_image_8bit(capture)) {
      const auto& px = image->pixels;  // pixel 0 is background
      for (std::size_t p = 0; p < px.size(); p += std::size_t(image->channels)) {
        const bool background = px[p] == px[0] && px[p + 1] == px[1] && px[p + 2] == px[2];
        bluish += !background && int(px[p + 2]) - int(px[p]) > 4;
      }
    }
    std::printf("%s %s: %zu bluish pixels\n", package.c_str(), args.c_str(), bluish);
    return {nlohmann::json::parse(sample_test::slurp(stats))["frames"], bluish};
  }
};

TEST_F(TexturedStreamingSample, TexturesStreamWithinTheBudgetsAndShow) {
  // Budgets below what the fly-in wants, textures included.
  const auto [frames, bluish] = sample("--textured --system-budget 0.6 --video-budget 0.4", "textured");
  ASSERT_EQ(frames.size(), 30u);
  std::uint64_t peak_video = 0;
  for (const auto& f : frames) {
    EXPECT_TRUE(f["textured"].get<bool>());
    EXPECT_LE(f["system_bytes"].get<std::uint64_t>(), f["system_budget"].get<std::uint64_t>()) << f["frame"];
    EXPECT_LE(f["video_bytes"].get<std::uint64_t>(), f["video_budget"].get<std::uint64_t>()) << f["frame"];
    peak_video = std::max(peak_video, f["video_bytes"].get<std::uint64_t>());
  }
  EXPECT_GT(peak_video, 200'000u) << "the budget should bind";
  // The same package drawn untextured is grey (albedo 0.8 under a white light): the
  // veins are the textures'.
  const auto [plain_frames, plain_bluish] = sample("", "textured");
  EXPECT_FALSE(plain_frames.back()["textured"].get<bool>());
  EXPECT_GT(bluish, 100u);
  EXPECT_LT(plain_bluish, 10u);
}

TEST_F(TexturedStreamingSample, TexturedWithoutTexturesIsOneClearError) {
  const auto r = run(SAMPLE_EXE, "--textured " + (dir_ / "plain.ipb").string());
  sample_test::expect_one_line_error(r, "plain.ipb");
  EXPECT_NE(r.err.find("no textures"), std::string::npos) << r.err;
}

TEST_F(StreamingSample, CorruptPackageIsOneClearError) {
  std::ofstream(dir_ / "junk.ipb") << "IPBS this is not a package";
  const auto r = run(SAMPLE_EXE, (dir_ / "junk.ipb").string());
  sample_test::expect_one_line_error(r, "junk.ipb");
}

TEST_F(StreamingSample, NumericOptionsOutOfRangeAreOneClearError) {
  // Each would once wrap (a negative budget as 18446744073704551616), fall back in
  // silence, or hang (an endless simulated latency); NaN and infinity included.
  for (const std::string option : {"--video-budget -5", "--system-budget nan", "--upload-budget 0", "--io-latency 1e9",
                                   "--io-throttle -1", "--pace-ms inf", "--target-ms -2", "--lod-k nan",
                                   "--cluster-triangles 3"}) {
    const auto r = run(SAMPLE_EXE, "--frames 1 " + option + " " + package_.string());
    EXPECT_NE(r.exit_code, 0) << option;
    EXPECT_NE(r.err.find(option.substr(0, option.find(' '))), std::string::npos) << option << ": " << r.err;
  }
}

}  // namespace
