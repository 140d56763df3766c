// The GL playback against the CPU reference: the warp shader's HDR paraboloid
// equals decode_sky() at fractional times, with and without flow; the decoder
// thread delivers the frames the player asks for, after jumps back and forth.
#include <ictinus/gl/context.hpp>
#include <ictinus/videosky/gl_player.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sidecar.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::videosky;

namespace {

class GlPlayerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("ictinus_videosky_gl_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    DayOptions day;
    day.width = 128;
    day.supersample = 2;
    std::vector<ImageF> frames;
    for (int i = 0; i < 5; ++i) frames.push_back(render_sky_frame(day, 120.0f * i));
    EncodeOptions o;
    o.size = 64;
    auto r = encode_sky(frames, dir_ / "sky.isky", o);
    ASSERT_TRUE(r.ok()) << r.error().message;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
  }
  static fs::path dir_;
  std::unique_ptr<gl::Context> context_;
};
fs::path GlPlayerTest::dir_;

struct Difference {
  double mean_relative = 0.0;
  double fraction_over_5_percent = 0.0;
};
Difference compare(const ImageF& gpu, const ImageF& cpu) {
  Difference d;
  int n = 0, over = 0;
  for (int y = 0; y < cpu.height; ++y)
    for (int x = 0; x < cpu.width; ++x) {
      double num = 0.0, den = 0.0;
      for (int c = 0; c < 3; ++c) num += std::abs(gpu.at(x, y, c) - cpu.at(x, y, c)), den += cpu.at(x, y, c);
      const double rel = num / std::max(den, 1e-12);
      d.mean_relative += rel, ++n, over += rel > 0.05;
    }
  d.mean_relative /= n;
  d.fraction_over_5_percent = double(over) / n;
  return d;
}

}  // namespace

TEST_F(GlPlayerTest, ShaderEqualsCpuReferenceWithAndWithoutFlow) {
  auto sky = open_sky(dir_ / "sky.isky");
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  auto player = videosky::GlPlayer::open(dir_ / "sky.isky");
  ASSERT_TRUE(player.ok()) << player.error().message;
  for (const bool flow : {true, false})
    for (const double t : {0.0, 1.3, 2.5, 3.75}) {
      (*player)->set_use_flow(flow);
      ASSERT_TRUE((*player)->update(t, std::chrono::seconds(10))) << t;
      const ImageF gpu = (*player)->render_paraboloid(64);
      const ImageF cpu = decode_sky(*sky, t, flow, shlight::EnvLayout::kParaboloid);
      const Difference d = compare(gpu, cpu);
      // Equal up to the GPU's texture-filter precision (8-bit weights on llvmpipe)
      // and the hard edge of the sun disk.
      EXPECT_LT(d.mean_relative, 0.005) << "t " << t << " flow " << flow;
      EXPECT_LT(d.fraction_over_5_percent, 0.005) << "t " << t << " flow " << flow;
    }
  // And the flow does change the picture between frames (the comparison is not blind to it).
  (*player)->set_use_flow(true);
  ASSERT_TRUE((*player)->update(2.5, std::chrono::seconds(10)));
  const ImageF with_flow = (*player)->render_paraboloid(64);
  EXPECT_GT(compare(with_flow, decode_sky(*sky, 2.5, false, shlight::EnvLayout::kParaboloid)).mean_relative, 0.005);
}

TEST_F(GlPlayerTest, DecoderFollowsJumpsBackAndForth) {
  auto player = videosky::GlPlayer::open(dir_ / "sky.isky", {.ring_capacity = 2});
  ASSERT_TRUE(player.ok()) << player.error().message;
  auto sky = open_sky(dir_ / "sky.isky");
  ASSERT_TRUE(sky.ok());
  for (const double t : {3.5, 0.25, 2.0, 1.0, 3.9}) {
    ASSERT_TRUE((*player)->update(t, std::chrono::seconds(10))) << "time " << t;
    EXPECT_NEAR((*player)->displayed_time(), t, 1e-6);
    // The right frames are in the layers: the image matches the reference at that time.
    EXPECT_LT(compare((*player)->render_paraboloid(64), decode_sky(*sky, t, true, shlight::EnvLayout::kParaboloid))
                  .mean_relative,
              0.005)
        << "time " << t;
  }
  // The SH lighting the scene is the two frames' lerp.
  ASSERT_TRUE((*player)->update(1.25, std::chrono::seconds(10)));
  const shlight::SH9Color expected = sky->sidecar.frames[1].sh * 0.75f + sky->sidecar.frames[2].sh * 0.25f;
  EXPECT_NEAR((*player)->sh()[0].y, expected[0].y, 1e-5f * std::abs(expected[0].y));
}

TEST_F(GlPlayerTest, CorruptVideoIsNamed) {
  fs::copy_file(dir_ / "sky.isky", dir_ / "other.isky", fs::copy_options::overwrite_existing);
  auto sidecar = read_sidecar(dir_ / "other.isky");
  ASSERT_TRUE(sidecar.ok());
  sidecar->video_name = "missing.mp4";
  ASSERT_TRUE(write_sidecar(dir_ / "other.isky", *sidecar).ok());
  auto player = videosky::GlPlayer::open(dir_ / "other.isky");
  ASSERT_FALSE(player.ok());
  EXPECT_NE(player.error().message.find("missing.mp4"), std::string::npos) << player.error().message;
}
