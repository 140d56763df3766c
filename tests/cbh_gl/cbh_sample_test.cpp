// cbh_sample end to end, headless, on a grid of bunnies along the receding
// default camera path: the CBH draws the same image as drawing every cluster
// separately (no pop when a cluster moves into the coarse buffer), and in the far
// view a handful of draw calls covers every cluster.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
constexpr int kFrames = 6;

class CbhSample : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    SampleTest::SetUp();
  }

  // Runs the sample; returns the stats document, frames captured under `name`/.
  nlohmann::json sample(const std::string& name, const std::string& args) {
    const fs::path stats = dir_ / (name + ".json");
    const auto r = run(SAMPLE_EXE, "--size 256x160 --frames " + std::to_string(kFrames) +
                                       " --instances 4 --cluster-triangles 1024 --capture " + (dir_ / name).string() +
                                       "/ --stats " + stats.string() + " " + args + " " + kBunny.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(sample_test::slurp(stats));
  }

  Image8 frame(const std::string& name, int index) const {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%04d.png", index);
    auto image = load_image_8bit(dir_ / name / file);
    EXPECT_TRUE(image.ok()) << (dir_ / name / file);
    return image.ok() ? std::move(*image) : Image8{};
  }
};

TEST_F(CbhSample, SameImagesAsDrawingEveryClusterAndFewDrawsFarAway) {
  const auto with = sample("cbh", "");
  const auto without = sample("nocbh", "--no-cbh");
  ASSERT_EQ(with["frames"].size(), std::size_t(kFrames));
  ASSERT_EQ(without["frames"].size(), std::size_t(kFrames));
  bool mixed = false;
  for (int i = 0; i < kFrames; ++i) {
    const auto& a = with["frames"][i];
    const auto& b = without["frames"][i];
    const Image8 image_a = frame("cbh", i), image_b = frame("nocbh", i);
    ASSERT_EQ(image_a.pixels.size(), image_b.pixels.size());
    std::size_t differ = 0;
    for (std::size_t p = 0; p < image_a.pixels.size(); ++p) differ += image_a.pixels[p] != image_b.pixels[p];
    EXPECT_EQ(differ, 0u) << "frame " << i << ": the CBH changed the picture";
    EXPECT_LE(a["draw_calls"].get<int>(), b["draw_calls"].get<int>()) << "frame " << i;
    mixed |= a["clusters_via_cbh"].get<int>() > 0 && a["clusters_individual"].get<int>() > 0;
  }
  EXPECT_TRUE(mixed) << "no frame drew clusters both ways: the test cannot see a pop at the switch";
  // The last frame is far: everything coarse, a few draws for hundreds of clusters.
  const auto& last = with["frames"][kFrames - 1];
  const int clusters = last["clusters"].get<int>();
  ASSERT_GT(clusters, 100);
  EXPECT_EQ(last["clusters_via_cbh"].get<int>(), clusters);
  EXPECT_LE(last["draw_calls"].get<int>(), std::max(1, clusters / 100));
  EXPECT_GE(without["frames"][kFrames - 1]["draw_calls"].get<int>(), clusters / 2);
}

TEST_F(CbhSample, MultiDrawIndirectDrawsTheSameImage) {
  const auto loop = sample("loop", "--debug-view cbh");
  const auto mdi = sample("mdi", "--debug-view cbh --multi-draw");
  for (int i = 0; i < kFrames; ++i) {
    const Image8 a = frame("loop", i), b = frame("mdi", i);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_TRUE(a.pixels == b.pixels) << "frame " << i;
  }
}

TEST_F(CbhSample, MissingInputIsOneClearError) {
  const auto r = run(SAMPLE_EXE, "/nonexistent/scene.off");
  sample_test::expect_one_line_error(r, "/nonexistent/scene.off");
}

}  // namespace
