// Sun extraction (sun.hpp): on a synthetic sky with a known disk, half of it under
// a cloud, the direction is within the disk's radius and the energy and the
// sun-free SH match the truth the test built; on the real sunrise and sunset skies
// the direction is within 2 degrees of the brightest disk's centre (found here
// independently: the peak of a 5x5-filtered luminance), and the sunrise's SH
// irradiance plus the sun as a directional light matches brute-force integration
// (R&H's 3%, which the SH alone misses with the sun in it: 8.4%).
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sun.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>

using namespace ictinus;
using namespace ictinus::shlight;
namespace fs = std::filesystem;

namespace {

const fs::path kSkies = fs::path(ICTINUS_DATA_DIR) / "skies";

float degrees_between(vec3 a, vec3 b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

vec3 clear_sky(const vec3& d) { return vec3(0.3f, 0.5f, 1.0f) * (0.2f + 0.8f * std::max(d.y, 0.0f)) + 0.05f; }

// A latlong sky with a sun disk of `radius_deg` toward `sun_dir`, radiance `sun`;
// texels of the disk on the +x side of its centre are dimmed to 20% by a cloud.
struct SyntheticSky {
  ImageF with_sun, without_sun;
  vec3 sun_irradiance{0.0f};  // the disk's excess over the clear sky, summed with exact solid angles
};

SyntheticSky make_sky(vec3 sun_dir, float radius_deg, vec3 sun, bool cloud) {
  const int w = 1024, h = 512;
  SyntheticSky s{ImageF(w, h, 3), ImageF(w, h, 3), vec3(0.0f)};
  const float cos_r = std::cos(glm::radians(radius_deg));
  const vec3 side = glm::normalize(glm::cross(sun_dir, vec3(0, 1, 0)));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const vec3 d = texel_direction(EnvLayout::kLatlong, x, y, w, h);
      const vec3 base = clear_sky(d);
      vec3 value = base;
      if (glm::dot(d, sun_dir) >= cos_r) {
        const float cover = cloud && glm::dot(d - sun_dir, side) > 0.0f ? 0.2f : 1.0f;
        value = base + cover * sun;
        s.sun_irradiance += cover * sun * float(texel_solid_angle(EnvLayout::kLatlong, x, y, w, h));
      }
      for (int c = 0; c < 3; ++c) {
        s.with_sun.at(x, y, c) = value[c];
        s.without_sun.at(x, y, c) = base[c];
      }
    }
  return s;
}

TEST(SunExtraction, SyntheticDiskUnderAPartialCloud) {
  const vec3 dir = glm::normalize(vec3(0.6f, 0.35f, -0.7f));
  const SyntheticSky sky = make_sky(dir, 1.5f, vec3(3000.0f, 2700.0f, 2200.0f), /*cloud=*/true);
  auto found = extract_sun(sky.with_sun);
  ASSERT_TRUE(found.ok()) << found.error().message;
  const Sun& sun = found->sun;
  EXPECT_TRUE(sun.distinct);
  EXPECT_LT(degrees_between(sun.direction, dir), 1.5f);  // the cloud pulls it by less than the radius
  EXPECT_NEAR(sun.irradiance.x / sky.sun_irradiance.x, 1.0f, 0.03f);
  EXPECT_NEAR(sun.color.x / sun.color.z, 3000.0f / 2200.0f, 0.03f);
  // The sun-free SH is the clear sky's: irradiance within 1% at every normal.
  const SH9Color truth = project_environment_unchecked(sky.without_sun, EnvLayout::kLatlong);
  for (const vec3 n : {vec3(0, 1, 0), vec3(1, 0, 0), vec3(0, 0, -1), vec3(0, -1, 0), dir}) {
    const vec3 a = sh_irradiance(found->sky_without_sun, n), b = sh_irradiance(truth, n);
    EXPECT_LT(glm::length(a - b) / glm::length(b), 0.01f) << n.x << "," << n.y << "," << n.z;
  }
}

TEST(SunExtraction, OvercastSkyHasNoDistinctSun) {
  const SyntheticSky sky = make_sky(vec3(0, 1, 0), 1.0f, vec3(0.0f), false);
  auto found = extract_sun(sky.with_sun);
  ASSERT_TRUE(found.ok());
  EXPECT_FALSE(found->sun.distinct);
  // What it does find is a negligible share of the sky's light.
  EXPECT_LT(found->sun.intensity, 0.01f * sh_irradiance(found->sky, {0, 1, 0}).y);
}

// The brightest disk's centre, found independently: the peak of a 5x5 box-filtered luminance.
vec3 brightest_disk(const ImageF& sky) {
  float best = -1.0f;
  int bx = 0, by = 0;
  for (int y = 2; y < sky.height - 2; ++y)
    for (int x = 0; x < sky.width; ++x) {
      float sum = 0.0f;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = (x + dx + sky.width) % sky.width;
          sum += 0.2126f * sky.at(xx, y + dy, 0) + 0.7152f * sky.at(xx, y + dy, 1) + 0.0722f * sky.at(xx, y + dy, 2);
        }
      if (sum > best) best = sum, bx = x, by = y;
    }
  return texel_direction(EnvLayout::kLatlong, bx, by, sky.width, sky.height);
}

class RealSun : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!fs::exists(kSkies / "sunrise.exr")) GTEST_SKIP() << kSkies << " missing: run scripts/setup.sh";
  }
};

TEST_P(RealSun, DirectionWithinTwoDegreesOfTheBrightestDisk) {
  auto sky = load_image_float(kSkies / (std::string(GetParam()) + ".exr"));
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  auto found = extract_sun(*sky, {}, GetParam());
  ASSERT_TRUE(found.ok()) << found.error().message;
  const Sun& sun = found->sun;
  const float error = degrees_between(sun.direction, brightest_disk(*sky));
  std::printf(
      "%s: sun (%.3f, %.3f, %.3f), elevation %.1f deg, irradiance (%.2f, %.2f, %.2f), peak/background %.0f, "
      "radius %.2f deg, %d texels, %.2f deg from the disk's centre\n",
      GetParam(), sun.direction.x, sun.direction.y, sun.direction.z, glm::degrees(std::asin(sun.direction.y)),
      sun.irradiance.x, sun.irradiance.y, sun.irradiance.z, sun.peak_to_background, sun.radius_deg, sun.texels, error);
  EXPECT_LT(error, 2.0f);
  EXPECT_GT(sun.direction.y, -0.05f) << "a sunrise or sunset sun is at or above the horizon";
}

INSTANTIATE_TEST_SUITE_P(SunSkies, RealSun, ::testing::Values("sunrise", "sunset"));

TEST(SunExtraction, SunriseShPlusSunMatchesBruteForce) {
  if (!fs::exists(kSkies / "sunrise.exr")) GTEST_SKIP() << "run scripts/setup.sh";
  auto sky = load_image_float(kSkies / "sunrise.exr");
  ASSERT_TRUE(sky.ok());
  auto found = extract_sun(*sky);
  ASSERT_TRUE(found.ok());
  const Sun& sun = found->sun;
  double abs_error = 0.0, mean = 0.0, sh_only_error = 0.0;
  const int n = 48;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - y * y);
    const vec3 normal(float(r * std::cos(golden * i)), float(y), float(r * std::sin(golden * i)));
    const vec3 reference = integrate_irradiance(*sky, EnvLayout::kLatlong, normal);
    const vec3 approx = sh_irradiance(found->sky_without_sun, normal) +
                        sun.irradiance * std::max(glm::dot(normal, sun.direction), 0.0f);
    abs_error += glm::length(approx - reference);
    sh_only_error += glm::length(sh_irradiance(found->sky, normal) - reference);
    mean += glm::length(reference);
  }
  std::printf("sunrise: SH + sun %.4f, SH alone %.4f (mean |error| / mean irradiance)\n", abs_error / mean,
              sh_only_error / mean);
  EXPECT_LE(abs_error / mean, 0.03);
  EXPECT_LT(abs_error, sh_only_error);
}

TEST(SunExtraction, BadSkiesAreErrors) {
  ImageF black(64, 32, 3, 0.0f);
  auto none = extract_sun(black, {}, "black.exr");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("black.exr: "), std::string::npos);
  ImageF nan(64, 32, 3, 1.0f);
  nan.at(3, 3, 0) = std::numeric_limits<float>::quiet_NaN();
  auto bad = extract_sun(nan, {}, "nan.exr");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("NaN"), std::string::npos);
  EXPECT_FALSE(extract_sun(ImageF(64, 64, 3, 1.0f)).ok());  // not 2:1
  EXPECT_TRUE(extract_sun(ImageF(2, 1, 3, 1.0f)).ok());     // the smallest map: no crash, no sun
  EXPECT_FALSE(extract_sun(ImageF()).ok());
}

}  // namespace
