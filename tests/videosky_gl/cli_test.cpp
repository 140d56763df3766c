// ictinus-sky end to end: generate -> encode (with --report) -> decode, and one
// line naming the input for every kind of bad input.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

class IctinusSky : public sample_test::SampleTest {
 protected:
  sample_test::SampleRun sky(const std::string& args) const { return run_tool(ICTINUS_SKY_EXE, args); }
  // Drops progress lines (the tool draws progress on stderr).
  static std::string errors(const std::string& err) {
    std::string out, line;
    std::istringstream in(err);
    while (std::getline(in, line))
      if (line.rfind("ictinus-sky:", 0) == 0) out += line + "\n";
    return out;
  }
};

}  // namespace

TEST_F(IctinusSky, GenerateEncodeDecode) {
  const fs::path day = dir_ / "day";
  auto r = sky("generate -o " + day.string() + " --frames 4 --size 64");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(fs::exists(day / ("frame_000" + std::to_string(i) + ".exr")));
  const fs::path isky = dir_ / "sky.isky", report = dir_ / "r.json";
  r = sky("encode " + (day / "frame_0000.exr").string() + " " + (day / "frame_0001.exr").string() + " " +
          (day / "frame_0002.exr").string() + " " + (day / "frame_0003.exr").string() + " -o " + isky.string() +
          " --size 32 --report " + report.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "sky.mp4"));
  const auto j = nlohmann::json::parse(sample_test::slurp(report));
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["size"], 32);
  EXPECT_EQ(j["video_bytes"].get<std::uint64_t>(), fs::file_size(dir_ / "sky.mp4"));
  EXPECT_EQ(j["sidecar_bytes"].get<std::uint64_t>(), fs::file_size(isky));
  EXPECT_EQ(j["half_float_bytes"].get<std::uint64_t>(), 4u * 32 * 32 * 6);
  EXPECT_NEAR(j["ratio_vs_half_float"].get<double>(),
              double(4 * 32 * 32 * 6) / double(fs::file_size(dir_ / "sky.mp4") + fs::file_size(isky)), 1e-6);
  EXPECT_LT(j["mean_relative_error"].get<double>(), 0.2);

  // A failed encode over it (a frame that is not an image) leaves both files as
  // they were, and neither it nor the good one leaves a temporary behind.
  const std::string sidecar_before = sample_test::slurp(isky), video_before = sample_test::slurp(dir_ / "sky.mp4");
  std::ofstream(dir_ / "broken.exr") << "not an image";
  r = sky("encode " + (day / "frame_0000.exr").string() + " " + (dir_ / "broken.exr").string() + " -o " +
          isky.string() + " --size 32");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(sample_test::slurp(isky), sidecar_before);
  EXPECT_EQ(sample_test::slurp(dir_ / "sky.mp4"), video_before);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
  // An output that is an input (the sidecar, or the video beside it) is refused
  // before anything is written.
  const std::string frame1 = sample_test::slurp(day / "frame_0001.exr");
  for (const fs::path& out : {day / "frame_0001.exr", day / "sub" / ".." / "frame_0001.isky"}) {
    fs::create_directories(day / "sub");
    if (out.extension() == ".isky") fs::copy_file(day / "frame_0001.exr", day / "frame_0001.mp4");
    r = sky("encode " + (day / "frame_0000.exr").string() + " " + (day / "frame_0001.exr").string() + " " +
            (day / "frame_0001.mp4").string() + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 1) << out;
    EXPECT_NE(errors(r.err).find("it would be overwritten"), std::string::npos) << r.err;
  }
  EXPECT_EQ(sample_test::slurp(day / "frame_0001.exr"), frame1);
  // decode writes OpenEXR, so only under an .exr name.
  r = sky("decode " + isky.string() + " --time 1 -o " + (dir_ / "x.png").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(errors(r.err).find("x.png"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));

  r = sky("decode " + isky.string() + " --time 1.5 -o " + (dir_ / "out.exr").string() + " --height 16");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto out = load_image_float(dir_ / "out.exr");
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->width, 32);
  EXPECT_EQ(out->height, 16);
  // Upper half: sky (positive); lower half: outside the paraboloid, black.
  EXPECT_GT(out->at(16, 4, 1), 0.0f);
  EXPECT_EQ(out->at(16, 12, 1), 0.0f);
  r = sky("decode " + isky.string() + " --time 0.5 --layout paraboloid --no-flow -o " + (dir_ / "p.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = load_image_float(dir_ / "p.exr");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->width, 32);
  EXPECT_EQ(p->height, 32);
}

TEST_F(IctinusSky, BadInputIsOneLineNamingIt) {
  auto one_line = [&](const sample_test::SampleRun& r, const std::string& names) {
    EXPECT_EQ(r.exit_code, 1);
    const std::string e = errors(r.err);
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << r.err;
    EXPECT_NE(e.find(names), std::string::npos) << r.err;
  };
  one_line(sky("generate -o " + (dir_ / "d").string() + " --date 2026-02-31"), "2026-02-31");
  one_line(sky("generate -o " + (dir_ / "d").string() + " --start 23"), "below the horizon");
  one_line(sky("encode " + (dir_ / "missing.exr").string() + " -o " + (dir_ / "s.isky").string()), "missing.exr");
  ImageF bad(32, 16, 3, 1.0f);
  bad.at(3, 4, 0) = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(save_exr(dir_ / "nan.exr", bad).ok());
  one_line(sky("encode " + (dir_ / "nan.exr").string() + " -o " + (dir_ / "s.isky").string()), "nan.exr");
  one_line(sky("encode " + (dir_ / "nan.exr").string() + " -o " + (dir_ / "s.isky").string() + " --codec vp9"),
           "--codec");
  std::ofstream(dir_ / "junk.isky") << "junk";
  one_line(sky("decode " + (dir_ / "junk.isky").string() + " --time 0 -o " + (dir_ / "o.exr").string()), "junk.isky");
  // Sizes are bounded before anything is allocated (these once aborted with bad_alloc).
  one_line(sky("generate -o " + (dir_ / "big").string() + " --size 100000"), "--size");
  one_line(sky("encode " + (dir_ / "nan.exr").string() + " -o " + (dir_ / "s.isky").string() + " --size 100000"),
           "--size");
  one_line(
      sky("decode " + (dir_ / "junk.isky").string() + " --time 0 -o " + (dir_ / "o.exr").string() + " --height 100000"),
      "--height");
  EXPECT_FALSE(fs::exists(dir_ / "big")) << "nothing is written for a refused option";
  EXPECT_EQ(sky("--help").exit_code, 0);
}
