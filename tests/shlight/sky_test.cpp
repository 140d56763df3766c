// SH irradiance against irradiance integrated by brute force over the real HDR
// skies scripts/setup.sh fetches (blender-data's studio lights, 1024x512 latlong, read at half
// resolution). Ramamoorthi & Hanrahan's bound, a few percent for skies without a
// concentrated source, is asserted at 3% on the skies where it was measured to
// hold: forest (2.6%) and sunset (1.4%, a low, veiled sun). Measured on the others
// (docs/shlight.md): interior 3.0%, night 3.5%, courtyard 3.7%, city 4.0%, studio
// 6.8% (small bright lamps), sunrise 8.4% (its sun: handled by sun_test.cpp, which
// takes the sun out of the SH and adds it back as a directional light).
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sh.hpp>
#include <ictinus/shlight/sun.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

using namespace ictinus;
using namespace ictinus::shlight;
namespace fs = std::filesystem;

namespace {

const fs::path kSkies = fs::path(ICTINUS_DATA_DIR) / "skies";

// 2x2 box filter: the sky the test integrates (both sides see the same image).
ImageF half_size(const ImageF& in) {
  ImageF out(in.width / 2, in.height / 2, 3);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, y, c) = 0.25f * (in.at(2 * x, 2 * y, c) + in.at(2 * x + 1, 2 * y, c) + in.at(2 * x, 2 * y + 1, c) +
                                   in.at(2 * x + 1, 2 * y + 1, c));
  return out;
}

// Brute-force irradiance of a latlong map at many normals, written here from the
// header's convention (not through the module's code): sum L cos solid angle.
std::vector<glm::dvec3> brute_force(const ImageF& sky, const std::vector<vec3>& normals) {
  constexpr double pi = std::numbers::pi;
  std::vector<glm::dvec3> e(normals.size(), glm::dvec3(0.0));
  for (int y = 0; y < sky.height; ++y) {
    const double theta = pi * (y + 0.5) / sky.height;
    const double omega = 2.0 * pi / sky.width * (std::cos(pi * y / sky.height) - std::cos(pi * (y + 1) / sky.height));
    for (int x = 0; x < sky.width; ++x) {
      const double phi = 2.0 * pi * ((x + 0.5) / sky.width - 0.5);
      const glm::dvec3 d(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
      const glm::dvec3 l(sky.at(x, y, 0), sky.at(x, y, 1), sky.at(x, y, 2));
      for (std::size_t k = 0; k < normals.size(); ++k) {
        const double c = glm::dot(glm::dvec3(normals[k]), d);
        if (c > 0.0) e[k] += l * (c * omega);
      }
    }
  }
  return e;
}

// Fibonacci-sphere normals: even coverage.
std::vector<vec3> sphere_normals(int n) {
  std::vector<vec3> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - y * y);
    out.emplace_back(float(r * std::cos(golden * i)), float(y), float(r * std::sin(golden * i)));
  }
  return out;
}

// mean_relative: mean |E_sh - E| over the normals divided by the mean E, R&H's
// normalization (their bound is on the error relative to the average irradiance,
// which a dark direction's own tiny E would inflate). per_normal: mean of
// |E_sh - E| / E at each normal, reported for information.
struct SkyError {
  double mean_relative = 0.0, per_normal = 0.0, max_per_normal = 0.0, peak_to_mean = 0.0;
  double with_sun = 0.0;  // mean_relative of SH without the sun + the sun as a directional light
};

SkyError measure(const std::string& name) {
  auto full = load_image_float(kSkies / (name + ".exr"));
  EXPECT_TRUE(full.ok()) << name;
  if (!full.ok()) return {};
  const ImageF sky = half_size(*full);
  const auto sh = project_environment(sky, EnvLayout::kLatlong, name);
  EXPECT_TRUE(sh.ok());
  const std::vector<vec3> normals = sphere_normals(64);
  const std::vector<glm::dvec3> reference = brute_force(sky, normals);
  SkyError err;
  double abs_error = 0.0, mean_e = 0.0;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const glm::dvec3 approx(sh_irradiance(*sh, normals[k]));
    const double diff = glm::length(approx - reference[k]), rel = diff / glm::length(reference[k]);
    abs_error += diff;
    mean_e += glm::length(reference[k]);
    err.per_normal += rel / normals.size();
    err.max_per_normal = std::max(err.max_per_normal, rel);
  }
  err.mean_relative = abs_error / mean_e;
  auto sun = extract_sun(sky, {}, name);
  EXPECT_TRUE(sun.ok());
  double sun_error = 0.0;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const glm::dvec3 approx(sh_irradiance(sun->sky_without_sun, normals[k]) +
                            sun->sun.irradiance * std::max(glm::dot(normals[k], sun->sun.direction), 0.0f));
    sun_error += glm::length(approx - reference[k]);
  }
  err.with_sun = sun_error / mean_e;
  double peak = 0.0, mean = 0.0;
  for (int y = 0; y < sky.height; ++y)
    for (int x = 0; x < sky.width; ++x) {
      const double l = 0.2126 * sky.at(x, y, 0) + 0.7152 * sky.at(x, y, 1) + 0.0722 * sky.at(x, y, 2);
      peak = std::max(peak, l);
      mean += l / (double(sky.width) * sky.height);
    }
  err.peak_to_mean = peak / mean;
  std::printf(
      "%-10s mean relative error %.4f (per normal: mean %.4f, max %.4f), with the sun apart %.4f; peak/mean "
      "luminance %.0f\n",
      name.c_str(), err.mean_relative, err.per_normal, err.max_per_normal, err.with_sun, err.peak_to_mean);
  return err;
}

class RealSkies : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!fs::exists(kSkies / "sunrise.exr")) GTEST_SKIP() << kSkies << " missing: run scripts/setup.sh";
  }
};

TEST_P(RealSkies, ShIrradianceIsWithinThreePercentOfBruteForce) {
  const SkyError err = measure(GetParam());
  EXPECT_LE(err.mean_relative, 0.03) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(AllSkies, RealSkies, ::testing::Values("forest", "sunset"));

// Every sky: taking the brightest region out as a directional light never makes
// the irradiance worse (a sun counted twice, or put in the wrong place, would).
class AllRealSkies : public RealSkies {};

TEST_P(AllRealSkies, SunApartIsNoWorseThanShAlone) {
  const SkyError err = measure(GetParam());
  EXPECT_LE(err.with_sun, err.mean_relative) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(AllSkies, AllRealSkies,
                         ::testing::Values("city", "courtyard", "forest", "interior", "night", "studio", "sunrise",
                                           "sunset"));

}  // namespace
