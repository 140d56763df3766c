// The video-sky preprocess and its CPU reference: validation, resampling,
// range reduction, SH, sun, sidecar, video round trip, flow interpolation.
#include <ictinus/core/image_io.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/sh.hpp>
#include <ictinus/videosky/playback.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sidecar.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::videosky;
using shlight::EnvLayout;

namespace {

constexpr vec3 kRec709{0.2126f, 0.7152f, 0.0722f};

fs::path scratch(const std::string& name) {
  // Per process: CTest runs each test in its own process, in parallel.
  const fs::path dir = fs::temp_directory_path() / ("ictinus_videosky_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ImageF constant_map(int w, int h, vec3 v) {
  ImageF m(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = v[c];
  return m;
}

// The test's own metric: the log-luminance PSNR over the paraboloid's disk (peak:
// the reference's log2 range), so a bug in hdr_error cannot hide one in decode.
double log_psnr(const ImageF& test, const ImageF& ref) {
  const int n = ref.width;
  double mse = 0.0, lo = 1e30, hi = -1e30, mean = 0.0;
  int count = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const float s = 2.0f * (x + 0.5f) / n - 1.0f, t = 2.0f * (y + 0.5f) / n - 1.0f;
        if (s * s + t * t >= 1.0f) continue;
        const double yr = glm::dot(vec3(ref.at(x, y, 0), ref.at(x, y, 1), ref.at(x, y, 2)), kRec709);
        const double yt = glm::dot(vec3(test.at(x, y, 0), test.at(x, y, 1), test.at(x, y, 2)), kRec709);
        if (pass == 0) {
          mean += yr, ++count;
          continue;
        }
        const double d = 1e-4 * mean / count;
        const double lr = std::log2(yr + d), lt = std::log2(std::max(yt, 0.0) + d);
        lo = std::min(lo, lr), hi = std::max(hi, lr);
        mse += (lt - lr) * (lt - lr);
      }
  mse /= count;
  return 10.0 * std::log10((hi - lo) * (hi - lo) / mse);
}

double mean_relative(const ImageF& test, const ImageF& ref) {
  const int n = ref.width;
  double sum = 0.0;
  int count = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float s = 2.0f * (x + 0.5f) / n - 1.0f, t = 2.0f * (y + 0.5f) / n - 1.0f;
      if (s * s + t * t >= 1.0f) continue;
      double num = 0.0, den = 0.0;
      for (int c = 0; c < 3; ++c) num += std::abs(test.at(x, y, c) - ref.at(x, y, c)), den += ref.at(x, y, c);
      if (den > 0.0) sum += num / den, ++count;
    }
  return sum / count;
}

DayOptions small_day() {
  DayOptions o;
  o.width = 256;
  o.supersample = 2;
  return o;
}

}  // namespace

TEST(Validation, NanInfNegativeRejectedTinyNegativeClamped) {
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.5f}) {
    ImageF f = constant_map(16, 8, vec3(1.0f));
    f.at(3, 2, 1) = bad;
    auto r = validate_frame(f, "day/frame_0007.exr");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("day/frame_0007.exr"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("(3, 2)"), std::string::npos) << r.error().message;
  }
  ImageF f = constant_map(16, 8, vec3(1.0f));
  f.at(5, 5, 0) = -1e-4f;
  int warnings = 0;
  Reporter reporter;
  reporter.log = [&](LogLevel level, std::string_view text) {
    warnings += level == LogLevel::kWarning && text.find("clamped") != std::string_view::npos;
  };
  ASSERT_TRUE(validate_frame(f, "f", reporter).ok());
  EXPECT_EQ(f.at(5, 5, 0), 0.0f);
  EXPECT_EQ(warnings, 1);
}

TEST(Validation, MissingFrameAndFrameOfAnotherSizeNamed) {
  const fs::path dir = scratch("validation");
  ASSERT_TRUE(save_exr(dir / "a.exr", constant_map(32, 16, vec3(1.0f))).ok());
  ASSERT_TRUE(save_exr(dir / "b.exr", constant_map(64, 32, vec3(1.0f))).ok());
  EncodeOptions o;
  o.size = 16;
  const std::vector<fs::path> mismatched{dir / "a.exr", dir / "b.exr"};
  auto r = encode_sky_files(mismatched, dir / "sky.isky", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("b.exr: 64x32, the other frames are 32x16"), std::string::npos) << r.error().message;
  const std::vector<fs::path> missing{dir / "a.exr", dir / "gone.exr"};
  r = encode_sky_files(missing, dir / "sky.isky", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("gone.exr: no such frame"), std::string::npos) << r.error().message;
  // Not 2:1 for latlong.
  const std::vector<ImageF> square{constant_map(32, 32, vec3(1.0f))};
  r = encode_sky(square, dir / "sky.isky", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("2:1"), std::string::npos) << r.error().message;
  fs::remove_all(dir);
}

TEST(Resampling, ConstantStaysConstantAndDirectionsLandWhereTheLayoutSays) {
  const ImageF p = resample_to_paraboloid(constant_map(64, 32, vec3(2.0f, 1.0f, 0.5f)), EnvLayout::kLatlong, 32);
  for (float v : p.pixels) EXPECT_TRUE(v == 2.0f || v == 1.0f || v == 0.5f);
  // A bright spot at +X, 30 deg up, in a latlong map and in an angular map.
  const vec3 dir = glm::normalize(vec3(std::cos(0.5236f), std::sin(0.5236f), 0.0f));
  for (const EnvLayout layout : {EnvLayout::kLatlong, EnvLayout::kAngular}) {
    const int w = layout == EnvLayout::kLatlong ? 256 : 128, h = 128;
    ImageF m(w, h, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float spot = glm::dot(shlight::texel_direction(layout, x, y, w, h), dir) > 0.99f ? 100.0f : 0.0f;
        for (int c = 0; c < 3; ++c) m.at(x, y, c) = spot;
      }
    const ImageF par = resample_to_paraboloid(m, layout, 64);
    double sx = 0, sy = 0, sum = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        sx += par.at(x, y, 0) * (x + 0.5), sy += par.at(x, y, 0) * (y + 0.5), sum += par.at(x, y, 0);
    ASSERT_GT(sum, 0.0);
    const vec2 expected = shlight::paraboloid_uv(dir) * 64.0f;  // right of centre (+X), on the middle row
    EXPECT_NEAR(sx / sum, expected.x, 1.0) << shlight::to_string(layout);
    EXPECT_NEAR(sy / sum, expected.y, 1.0) << shlight::to_string(layout);
  }
}

TEST(Resampling, SupersamplingKeepsTheSunsEnergy) {
  // One hot latlong texel (a sun smaller than a paraboloid texel): the resampled
  // map's radiance x solid angle matches the source's, to a few percent, wherever
  // the texel falls; with one tap per texel it does not.
  const int w = 512, h = 256;
  for (const int column : {300, 301, 302}) {
    ImageF m = constant_map(w, h, vec3(0.0f));
    m.at(column, 80, 0) = 1e4f;
    const double source = 1e4 * shlight::texel_solid_angle(EnvLayout::kLatlong, column, 80, w, h);
    auto energy = [](const ImageF& p) {
      double e = 0.0;
      for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x)
          e += p.at(x, y, 0) * shlight::texel_solid_angle(EnvLayout::kParaboloid, x, y, p.width, p.height);
      return e;
    };
    EXPECT_NEAR(energy(resample_to_paraboloid(m, EnvLayout::kLatlong, 64, 8)) / source, 1.0, 0.08) << column;
  }
}

TEST(RangeReduction, RoundTripWithinHalfAnEightBitLogStep) {
  DayOptions day = small_day();
  day.width = 128;
  const ImageF frame = render_sky_frame(day, 0.0f);
  const ImageF par = resample_to_paraboloid(frame, EnvLayout::kLatlong, 64);
  shlight::Sun sun;
  const ReducedFrame r = reduce_frame(par, sun, vec3(0.0f), 0.5f);
  const ImageF back = restore_frame(r.pixels, r.params);
  const double step = (r.params.log_hi - r.params.log_lo) / 255.0;
  const double bound = std::exp2(0.5 * step) - 1.0;  // the worst quantization error, relative
  ASSERT_GT(r.params.log_hi, r.params.log_lo);
  // Inside the circle, every value within the log range is restored to half a step;
  // the range is the 0.2 and 99.9 percentiles, so at most ~0.3% of values clip.
  std::size_t values = 0, outside_bound = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float s = (x + 0.5f) / 32.0f - 1.0f, t = (y + 0.5f) / 32.0f - 1.0f;
      if (s * s + t * t >= 1.0f) continue;
      for (int c = 0; c < 3; ++c) {
        ASSERT_GT(par.at(x, y, c), 0.0f);
        ++values;
        outside_bound += std::abs(back.at(x, y, c) / par.at(x, y, c) - 1.0f) > bound * 1.001 + 1e-5;
      }
    }
  EXPECT_LE(double(outside_bound), 0.004 * double(values)) << outside_bound << " of " << values;
  // The divisor takes out the SH: the reduced map spans far fewer stops than the frame.
  float lo = 1e30f, hi = 0.0f;
  for (float v : par.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_LT(r.params.log_hi - r.params.log_lo, std::log2(hi / lo));
}

TEST(Sidecar, RoundTripAndCorruptionNamed) {
  const fs::path dir = scratch("sidecar");
  Sidecar s;
  s.frame_count = 3;
  s.size = 64;
  s.flow_grid = 4;
  s.video_name = "sky.mp4";
  s.video_bytes = 1234;
  s.video_crc = 0xdeadbeef;
  for (int i = 0; i < 3; ++i) {
    FrameParams p;
    p.sh[0] = vec3(1.0f + i, 2.0f, 3.0f);
    p.sh[8] = vec3(-0.5f);
    p.log_lo = -3.0f - i;
    p.log_hi = 5.0f;
    p.sun_direction = glm::normalize(vec3(1, 1, i));
    s.frames.push_back(p);
  }
  for (int i = 0; i < 2; ++i) {
    std::vector<vec2> f(16);
    for (int k = 0; k < 16; ++k) f[k] = vec2(0.01f * k, -0.003f * i);
    s.flow.push_back(f);
  }
  ASSERT_TRUE(write_sidecar(dir / "a.isky", s).ok());
  auto back = read_sidecar(dir / "a.isky");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->frame_count, 3);
  EXPECT_EQ(back->video_name, "sky.mp4");
  EXPECT_EQ(back->video_crc, 0xdeadbeefu);
  EXPECT_EQ(back->frames[2].sh[0].x, 3.0f);
  EXPECT_EQ(back->frames[1].log_lo, -4.0f);
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(back->flow[0][k].x, 0.01f * k, 2e-4f);  // half-float precision

  std::ifstream in(dir / "a.isky", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  auto expect_error = [&](const std::string& content, const std::string& what) {
    std::ofstream(dir / "b.isky", std::ios::binary) << content;
    auto r = read_sidecar(dir / "b.isky");
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_NE(r.error().message.find("b.isky"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  };
  std::string flipped = bytes;
  flipped[100] ^= 0x10;
  expect_error(flipped, "checksum");
  expect_error(bytes.substr(0, bytes.size() - 7), "truncated");
  expect_error(bytes.substr(0, 20), "truncated");
  std::string magic = bytes;
  magic[0] = 'X';
  expect_error(magic, "not a video-sky sidecar");
  std::string version = bytes;
  version[4] = 9;
  expect_error(version, "version 9");
  fs::remove_all(dir);
}

// Encodes a short generated day once for the tests below.
class EncodedDay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch("day");
    const DayOptions day = small_day();
    for (int i = 0; i < 13; ++i) frames_.push_back(render_sky_frame(day, 60.0f * i));
    // Every 4th frame: played back at 1/4 of the frame rate.
    std::vector<ImageF> kept{frames_[0], frames_[4], frames_[8], frames_[12]};
    EncodeOptions o;
    o.size = 128;
    auto r = encode_sky(kept, dir_ / "quarter.isky", o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    report_ = *r;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static std::vector<ImageF> frames_;
  static EncodeReport report_;
};
fs::path EncodedDay::dir_;
std::vector<ImageF> EncodedDay::frames_;
EncodeReport EncodedDay::report_;

TEST_F(EncodedDay, SidecarShPlusSunEqualsDirectProjectionOfTheFrame) {
  auto sky = open_sky(dir_ / "quarter.isky");
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  for (int k = 0; k < 4; ++k) {
    // Direct projection of the input latlong's upper hemisphere, texel by texel.
    const ImageF& f = frames_[4 * k];
    shlight::SH9Color direct;
    for (int y = 0; y < f.height / 2; ++y)
      for (int x = 0; x < f.width; ++x)
        shlight::sh_add_direction(direct, shlight::texel_direction(EnvLayout::kLatlong, x, y, f.width, f.height),
                                  vec3(f.at(x, y, 0), f.at(x, y, 1), f.at(x, y, 2)),
                                  float(shlight::texel_solid_angle(EnvLayout::kLatlong, x, y, f.width, f.height)));
    const FrameParams& p = sky->sidecar.frames[k];
    shlight::SH9Color stored = p.sh;
    shlight::sh_add_direction(stored, p.sun_direction, p.sun_irradiance, 1.0f);
    const float scale = glm::length(direct[0]);
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(stored[i][c], direct[i][c], 0.02f * scale) << "frame " << k << " coefficient " << i;
  }
}

TEST(Flow, AtTheZenithItFollowsTheWind) {
  // Two frames 2 minutes apart, the sun low in the west (far from the zenith).
  DayOptions day = small_day();
  day.start_solar_h = 17.5f;
  day.clouds.coverage = 0.6f;
  const std::vector<ImageF> frames{render_sky_frame(day, 0.0f), render_sky_frame(day, 120.0f)};
  const fs::path dir = scratch("wind");
  EncodeOptions o;
  o.size = 128;
  ASSERT_TRUE(encode_sky(frames, dir / "wind.isky", o).ok());
  auto sidecar = read_sidecar(dir / "wind.isky");
  ASSERT_TRUE(sidecar.ok()) << sidecar.error().message;
  const std::vector<vec2>& flow = sidecar->flow[0];
  fs::remove_all(dir);
  // Near the zenith a point (x, H, z) of the cloud plane is at u = 0.5 + x / (4H),
  // v = 0.5 + z / (4H) (to first order; the central 4x4 cells reach 28 deg from the
  // zenith, where the scale is 0.82 of that): clouds move by wind * dt / (4H).
  const CloudOptions clouds = day.clouds;
  const vec2 expected = clouds.wind_mps * 120.0f / (4.0f * clouds.height_m);
  vec2 mean(0.0f);
  for (int y = 6; y < 10; ++y)
    for (int x = 6; x < 10; ++x) mean += flow[y * 16 + x] / 16.0f;
  std::printf("zenith flow (%.4f, %.4f), wind predicts (%.4f, %.4f)\n", mean.x, mean.y, expected.x, expected.y);
  // Direction: the wind's, within 10 degrees. Length: the image is static sky plus
  // moving clouds, and a flow fitted to both lags the clouds (here by ~25%); a flow
  // of the wrong scale (pixels for texture units) or sign is far outside.
  const float angle = std::acos(glm::dot(glm::normalize(mean), glm::normalize(expected))) * 180.0f / kPi;
  EXPECT_LT(angle, 10.0f);
  EXPECT_GT(glm::length(mean), 0.6f * glm::length(expected));
  EXPECT_LT(glm::length(mean), 1.1f * glm::length(expected));
}

TEST_F(EncodedDay, FlowInterpolationBeatsLerpOnHeldOutFrames) {
  auto sky = open_sky(dir_ / "quarter.isky");
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  double flow_sum = 0.0, lerp_sum = 0.0;
  double worst = 1e9;
  for (int held = 1; held < 12; ++held) {
    if (held % 4 == 0) continue;
    const ImageF truth = resample_to_paraboloid(frames_[held], EnvLayout::kLatlong, 128);
    const double t = held / 4.0;
    const double with_flow = log_psnr(decode_sky(*sky, t, true, EnvLayout::kParaboloid), truth);
    const double lerp = log_psnr(decode_sky(*sky, t, false, EnvLayout::kParaboloid), truth);
    std::printf("held-out frame %2d (T = %.2f): flow %.2f dB, lerp %.2f dB\n", held, t, with_flow, lerp);
    flow_sum += with_flow, lerp_sum += lerp, worst = std::min(worst, with_flow - lerp);
  }
  std::printf("mean log PSNR over 9 held-out frames: flow %.2f dB, lerp %.2f dB\n", flow_sum / 9, lerp_sum / 9);
  RecordProperty("flow_log_psnr_db", std::to_string(flow_sum / 9));
  RecordProperty("lerp_log_psnr_db", std::to_string(lerp_sum / 9));
  EXPECT_GT(flow_sum / 9, lerp_sum / 9 + 0.5);
  EXPECT_GT(worst, -0.2);  // and never clearly worse than lerp on any held-out frame
}

TEST_F(EncodedDay, DecodeAtIntegerTimesIsTheFrameAndCorruptVideoIsNamed) {
  auto sky = open_sky(dir_ / "quarter.isky");
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  const ImageF truth = resample_to_paraboloid(frames_[4], EnvLayout::kLatlong, 128);
  EXPECT_LT(mean_relative(decode_sky(*sky, 1.0, true, EnvLayout::kParaboloid), truth), 0.05);
  // Flipped bytes in the video: the sidecar's checksum catches it.
  fs::copy_file(dir_ / "quarter.isky", dir_ / "broken.isky", fs::copy_options::overwrite_existing);
  std::ifstream in(dir_ / "quarter.mp4", std::ios::binary);
  std::string video((std::istreambuf_iterator<char>(in)), {});
  video[video.size() / 2] ^= 0x55;
  std::ofstream(dir_ / "quarter_copy.mp4", std::ios::binary) << video;
  fs::rename(dir_ / "quarter.mp4", dir_ / "quarter.mp4.bak");
  fs::rename(dir_ / "quarter_copy.mp4", dir_ / "quarter.mp4");
  auto broken = open_sky(dir_ / "broken.isky");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("quarter.mp4: the video does not match its sidecar"), std::string::npos)
      << broken.error().message;
  fs::remove(dir_ / "quarter.mp4");
  broken = open_sky(dir_ / "broken.isky");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("missing"), std::string::npos) << broken.error().message;
  fs::rename(dir_ / "quarter.mp4.bak", dir_ / "quarter.mp4");
}

TEST(RealSkies, RoundTripCompressionAndError) {
  const fs::path skies = fs::path(ICTINUS_DATA_DIR) / "skies";
  std::vector<fs::path> frames;
  for (const char* name : {"city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset"})
    if (fs::exists(skies / (std::string(name) + ".exr"))) frames.push_back(skies / (std::string(name) + ".exr"));
  if (frames.size() < 2) GTEST_SKIP() << skies << " missing: run scripts/setup.sh";
  const fs::path dir = scratch("real");
  EncodeOptions o;
  o.size = 256;
  o.supersample = 2;
  auto r = encode_sky_files(frames, dir / "real.isky", o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf(
      "%zu real skies at %d^2 %s: video %llu B + sidecar %llu B, %.1fx vs half-float paraboloid frames, "
      "%.1fx vs the half-float inputs; mean relative error %.4f (8-bit quantization alone %.4f), log PSNR "
      "%.1f dB\n",
      frames.size(), r->size, to_string(r->codec), (unsigned long long)r->video_bytes,
      (unsigned long long)r->sidecar_bytes, r->ratio_vs_half_float, r->ratio_vs_input_half_float,
      r->mean_relative_error, r->quantization_relative_error, r->log_psnr_db);
  RecordProperty("ratio_vs_half_float", std::to_string(r->ratio_vs_half_float));
  RecordProperty("mean_relative_error", std::to_string(r->mean_relative_error));
  RecordProperty("log_psnr_db", std::to_string(r->log_psnr_db));
  // The test's own check of one frame, independent of the report's metric.
  auto sky = open_sky(dir / "real.isky");
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  auto first = load_frame(frames[0]);
  ASSERT_TRUE(first.ok());
  const ImageF truth = resample_to_paraboloid(*first, EnvLayout::kLatlong, 256, 2);
  const double own = mean_relative(decode_sky(*sky, 0.0, false, EnvLayout::kParaboloid), truth);
  std::printf("frame 0 (%s) by the test's own metric: mean relative error %.4f\n", frames[0].filename().c_str(), own);
  // Regression bounds around the measured figures (mean relative 0.14, 37 dB, 80x with
  // OpenCV 4.6's fixed H.264 CRF 23 on 8 unrelated skies: every frame a key frame).
  EXPECT_LT(own, 0.2);
  EXPECT_LT(r->mean_relative_error, 0.25);
  EXPECT_GT(r->log_psnr_db, 30.0);
  EXPECT_GT(r->ratio_vs_half_float, 40.0);
  fs::remove_all(dir);
}

TEST(AngularInput, SameSkyAsLatlongGivesSameShAndSun) {
  // The generated frame as a latlong map and as Debevec's angular map (nearest
  // lookup of the same directions): encoding either gives the same SH and sun.
  // Southern summer noon, so the sun is in the north, near the angular map's centre
  // (-Z), where its texels are finer than the latlong's and keep the sun's energy.
  DayOptions day = small_day();
  day.clouds.coverage = 0.2f;
  day.latitude_deg = -33.9f;
  day.date = "2026-12-21";
  day.start_solar_h = 12.0f;
  const ImageF latlong = render_sky_frame(day, 0.0f);
  const int n = 512;
  ImageF angular(n, n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const vec2 uv = shlight::latlong_uv(shlight::texel_direction(EnvLayout::kAngular, x, y, n, n));
      const int sx = std::min(int(uv.x * latlong.width), latlong.width - 1);
      const int sy = std::min(int(uv.y * latlong.height), latlong.height - 1);
      for (int c = 0; c < 3; ++c) angular.at(x, y, c) = latlong.at(sx, sy, c);
    }
  const fs::path dir = scratch("angular");
  EncodeOptions o;
  o.size = 64;
  const std::vector<ImageF> a{latlong, latlong}, b{angular, angular};
  ASSERT_TRUE(encode_sky(a, dir / "latlong.isky", o).ok());
  o.input_layout = EnvLayout::kAngular;
  auto encoded = encode_sky(b, dir / "angular.isky", o);
  ASSERT_TRUE(encoded.ok()) << encoded.error().message;
  auto sa = read_sidecar(dir / "latlong.isky"), sb = read_sidecar(dir / "angular.isky");
  ASSERT_TRUE(sa.ok() && sb.ok());
  const FrameParams &pa = sa->frames[0], &pb = sb->frames[0];
  EXPECT_GT(glm::dot(pa.sun_direction, pb.sun_direction), std::cos(2.0f * kPi / 180.0f));
  // Both found and took out the sun; the sky without it has the same SH. (The sun's
  // own irradiance is not compared: a nearest-lookup copy of a one-texel sun does
  // not keep its energy.)
  EXPECT_GT(pa.sun_irradiance.y, 0.0f);
  EXPECT_GT(pb.sun_irradiance.y, 0.0f);
  const shlight::SH9Color &ta = pa.sh, &tb = pb.sh;
  const float scale = glm::length(ta[0]);
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(tb[i][c], ta[i][c], 0.05f * scale) << "coefficient " << i;
  fs::remove_all(dir);
}
