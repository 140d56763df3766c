// ictinus-sh end to end: on a constant sky written as EXR, `project --json` gives
// L00 = 2 sqrt(pi) L and zero elsewhere, in the documented order with the axis
// convention stated; `irradiance` gives pi L; bad input (unknown layout, NaN pixel,
// wrong aspect, missing file, bad --normal) exits 1 with one line naming it.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <numbers>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

class IctinusSh : public sample_test::SampleTest {
 protected:
  // Runs ictinus-sh (no --headless: it is not a sample).
  sample_test::SampleRun sh(const std::string& args) const { return run_tool(ICTINUS_SH_EXE, args); }
  fs::path write_sky(const std::string& name, int w, int h, float value) const {
    const fs::path p = dir_ / name;
    EXPECT_TRUE(save_exr(p, ImageF(w, h, 3, value)).ok());
    return p;
  }
};

TEST_F(IctinusSh, ProjectsAConstantSkyToItsClosedForm) {
  const fs::path sky = write_sky("constant.exr", 256, 128, 0.5f);  // 0.5 is exact in half floats
  const auto r = sh("project " + sky.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto& c = doc["coefficients"];
  ASSERT_EQ(c.size(), 9u);
  EXPECT_NEAR(c[0][0].get<double>(), 2.0 * std::sqrt(std::numbers::pi) * 0.5, 1e-4);
  for (int i = 1; i < 9; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[i][k].get<double>(), 0.0, 1e-3) << i;
  EXPECT_EQ(doc["order"][1], "(1,-1)");
  EXPECT_EQ(doc["order"][8], "(2,2)");
  EXPECT_NE(doc["axis_convention"].get<std::string>().find("+Y up"), std::string::npos);
  EXPECT_EQ(doc["layout"], "latlong");

  const auto e = sh("irradiance " + sky.string() + " --normal 0.3,-1,2 --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto irradiance = nlohmann::json::parse(e.out)["irradiance"];
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(irradiance[k].get<double>(), std::numbers::pi * 0.5, 1e-3);
  const auto text = sh("project " + sky.string());
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("(2,-2)"), std::string::npos);
}

TEST_F(IctinusSh, HelpExplainsTheConvention) {
  const auto r = sh("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("(0,0) (1,-1) (1,0) (1,1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("paraboloid"), std::string::npos);
}

TEST_F(IctinusSh, BadInputIsOneLineNamingIt) {
  const fs::path sky = write_sky("sky.exr", 64, 32, 1.0f);
  sample_test::expect_one_line_error(sh("project " + sky.string() + " --layout spherical"), "spherical");
  sample_test::expect_one_line_error(sh("project " + sky.string() + " --layout cube"), "sky.exr");
  sample_test::expect_one_line_error(sh("project /no/such/sky.exr"), "/no/such/sky.exr");
  sample_test::expect_one_line_error(sh("irradiance " + sky.string() + " --normal 1,2"), "--normal");
  ImageF nan(64, 32, 3, 1.0f);
  nan.at(10, 5, 1) = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(save_exr(dir_ / "nan.exr", nan).ok());
  const auto r = sh("project " + (dir_ / "nan.exr").string());
  sample_test::expect_one_line_error(r, "nan.exr");
  EXPECT_NE(r.err.find("NaN"), std::string::npos) << r.err;
  // All-negative radiance (once projected to L00 = -3.54): refused as ictinus-sky encode refuses it.
  ASSERT_TRUE(save_exr(dir_ / "negative.exr", ImageF(64, 32, 3, -1.0f)).ok());
  const auto negative = sh("project " + (dir_ / "negative.exr").string());
  sample_test::expect_one_line_error(negative, "negative.exr");
  EXPECT_NE(negative.err.find("is negative"), std::string::npos) << negative.err;
}

}  // namespace
