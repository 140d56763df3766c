// The synthetic day against the published formulas: Preetham et al. 1999
// (Appendix A.2) zenith luminance and chromaticity, the Perez distribution's
// shape, the sun's position from spherical astronomy, the atmosphere's reddening.
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace ictinus;
using namespace ictinus::videosky;

namespace {

constexpr float kDeg = kPi / 180.0f;

// Linear sRGB -> CIE XYZ (inverse of the Rec. 709 matrix), to read chromaticity back.
vec3 srgb_to_xyz(const vec3& c) {
  return {0.4124f * c.x + 0.3576f * c.y + 0.1805f * c.z, 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z,
          0.0193f * c.x + 0.1192f * c.y + 0.9505f * c.z};
}

vec3 sun_at_zenith_angle(float zenith_deg) { return {std::sin(zenith_deg * kDeg), std::cos(zenith_deg * kDeg), 0.0f}; }

}  // namespace

TEST(PreethamSky, ZenithMatchesAppendixA2) {
  for (const float T : {2.0f, 3.0f, 6.0f})
    for (const float zenith_deg : {10.0f, 40.0f, 70.0f}) {
      const float ts = zenith_deg * kDeg;
      // The paper's zenith luminance (kcd/m^2) and chromaticity, written out here again.
      const float chi = (4.0f / 9.0f - T / 120.0f) * (kPi - 2.0f * ts);
      const float Yz = (4.0453f * T - 4.9710f) * std::tan(chi) - 0.2155f * T + 2.4192f;
      const float xz = T * T * (0.00166f * ts * ts * ts - 0.00375f * ts * ts + 0.00209f * ts) +
                       T * (-0.02903f * ts * ts * ts + 0.06377f * ts * ts - 0.03202f * ts + 0.00394f) +
                       (0.11693f * ts * ts * ts - 0.21196f * ts * ts + 0.06052f * ts + 0.25886f);
      const PreethamSky sky(sun_at_zenith_angle(zenith_deg), T);
      const vec3 xyz = srgb_to_xyz(sky.sky_radiance(vec3(0, 1, 0)));
      EXPECT_NEAR(xyz.y, Yz, 2e-3f * Yz) << "T " << T << " sun zenith " << zenith_deg;
      EXPECT_NEAR(xyz.x / (xyz.x + xyz.y + xyz.z), xz, 2e-3f) << "T " << T << " sun zenith " << zenith_deg;
    }
}

TEST(PreethamSky, PerezShapeBrightNearSunDarkestAwayFromIt) {
  const vec3 sun = sun_at_zenith_angle(50.0f);
  const PreethamSky sky(sun, 3.0f);
  auto luminance = [&](const vec3& d) { return srgb_to_xyz(sky.sky_radiance(glm::normalize(d))).y; };
  // Same altitude as the sun, 5 deg and 90 deg of azimuth away; and the antisolar side.
  const float alt = 40.0f * kDeg;
  auto at_azimuth = [&](float az_deg) {
    return vec3(std::cos(alt) * std::cos(az_deg * kDeg), std::sin(alt), std::cos(alt) * std::sin(az_deg * kDeg));
  };
  EXPECT_GT(luminance(at_azimuth(5.0f)), 2.0f * luminance(at_azimuth(90.0f)));
  // Clear skies are brighter toward the horizon than at 90 deg from the sun (Perez A < 0).
  EXPECT_GT(luminance(vec3(-0.98f, 0.2f, 0.0f)), luminance(vec3(0.0f, 1.0f, 0.3f)) * 0.5f);
  // Blue sky: more blue than red away from the sun.
  const vec3 c = sky.sky_radiance(glm::normalize(vec3(-0.5f, 0.8f, 0.3f)));
  EXPECT_GT(c.z, c.x);
}

TEST(SunPosition, SolsticeNoonAndEquinoxSunrise) {
  // Athens, June solstice (day 172: Cooper's declination 23.45 deg), solar noon:
  // altitude 90 - latitude + declination, due south.
  const SunPosition noon = sun_position(37.97f, 172, 12.0f);
  const float decl = 23.44f * std::sin(2.0f * kPi * (284.0f + 172.0f) / 365.0f);
  EXPECT_NEAR(noon.altitude_deg, 90.0f - 37.97f + decl, 0.01f);
  EXPECT_NEAR(noon.azimuth_deg, 180.0f, 0.01f);
  EXPECT_NEAR(noon.direction.z, std::cos(noon.altitude_deg * kDeg), 1e-4f);  // south is +Z
  // Equinox (declination 0 on day 81): the sun rises due east at 6:00 solar time.
  const SunPosition rise = sun_position(37.97f, 81, 6.0f);
  EXPECT_NEAR(rise.altitude_deg, 0.0f, 0.01f);
  EXPECT_NEAR(rise.azimuth_deg, 90.0f, 0.01f);
  EXPECT_NEAR(rise.direction.x, 1.0f, 1e-4f);
  // Afternoon: west of the meridian (azimuth > 180).
  EXPECT_GT(sun_position(37.97f, 172, 16.0f).azimuth_deg, 180.0f);
}

TEST(SunPosition, DayOfYear) {
  EXPECT_EQ(*day_of_year("2026-01-01"), 1);
  EXPECT_EQ(*day_of_year("2026-06-21"), 172);
  EXPECT_EQ(*day_of_year("2024-12-31"), 366);
  EXPECT_FALSE(day_of_year("2026-02-30").ok());
  EXPECT_FALSE(day_of_year("June 21").ok());
}

TEST(PreethamSky, SunDiskLuminanceAndReddening) {
  const PreethamSky high(sun_at_zenith_angle(0.0f), 3.0f), low(sun_at_zenith_angle(85.0f), 3.0f);
  const float lum = srgb_to_xyz(high.sun_radiance()).y;
  // Measured clear-sky sun luminance at the ground: about 1.0e9 to 1.6e9 cd/m^2.
  EXPECT_GT(lum, 0.9e6f);
  EXPECT_LT(lum, 1.6e6f);
  const vec3 h = high.sun_radiance(), l = low.sun_radiance();
  EXPECT_GT(l.x / l.z, 2.0f * (h.x / h.z));  // a low sun is much redder
  EXPECT_LT(srgb_to_xyz(l).y, 0.5f * lum);   // and dimmer (longer air mass)
}

TEST(SyntheticDay, FrameIsFiniteWithSunAsBrightestTexel) {
  DayOptions o;
  o.width = 64;
  o.clouds.coverage = 0.0f;
  ASSERT_TRUE(validate_day_options(o).ok());
  const ImageF f = render_sky_frame(o, 0.0f);
  ASSERT_EQ(f.width, 64);
  ASSERT_EQ(f.height, 32);
  float peak = 0.0f;
  int px = 0, py = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(f.at(x, y, c)) && f.at(x, y, c) >= 0.0f);
      if (f.at(x, y, 1) > peak) peak = f.at(x, y, 1), px = x, py = y;
    }
  const SunPosition sun = sun_position(o.latitude_deg, *day_of_year(o.date), o.start_solar_h);
  const vec2 uv = shlight::latlong_uv(sun.direction);
  EXPECT_NEAR(px, uv.x * f.width, 1.5f);
  EXPECT_NEAR(py, uv.y * f.height, 1.5f);
  EXPECT_LT(peak, 65504.0f);  // fits half floats
}

TEST(SyntheticDay, RejectsNightAndBadOptions) {
  DayOptions o;
  o.start_solar_h = 22.0f;
  auto r = validate_day_options(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("below the horizon"), std::string::npos) << r.error().message;
  o = DayOptions{};
  o.date = "2026-13-01";
  EXPECT_FALSE(validate_day_options(o).ok());
  o = DayOptions{};
  o.frames = 1;
  EXPECT_FALSE(validate_day_options(o).ok());
}
