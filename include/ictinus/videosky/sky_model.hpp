// ictinus/videosky/sky_model.hpp: a synthetic HDR sky time-lapse, the video sky's
// default input (there is no real HDR time-lapse in reach). Tier videosky_bake.
//
//  - Clear sky: A. J. Preetham, P. Shirley, B. Smits, "A Practical Analytic Model
//    for Daylight", SIGGRAPH 1999: the Perez et al. distribution of luminance and of
//    the chromaticities x, y (eq. 3, coefficients of Appendix A.2), zenith luminance
//    and chromaticity as functions of turbidity T and sun zenith angle (A.2), then
//    Yxy -> CIE XYZ -> linear sRGB (Rec. 709 primaries, D65).
//  - Sun position: solar declination (Cooper 1969), hour angle from solar time,
//    altitude and azimuth for a latitude (the standard spherical-astronomy formulas).
//  - Sun disk: angular radius 0.2665 deg, luminance 1.6e9 cd/m^2 outside the
//    atmosphere attenuated along the Kasten-Young air mass by the Linke-turbidity
//    broadband transmittance (Kasten's Rayleigh optical thickness), reddened per
//    channel by Rayleigh's lambda^-4 (680, 550, 440 nm).
//  - Clouds: fBm value noise on a horizontal plane at `cloud_height`, advected by the
//    wind, with coverage and sharpness; lit by the sky's zenith luminance plus a
//    Henyey-Greenstein forward-scattering term toward the sun, darker where thick,
//    blending over the sky and attenuating the sun (Beer-Lambert on the density).
//
// Units: luminance-scaled radiance in kcd/m^2 (Preetham's unit for Y), so a clear
// zenith is a few units and the sun about 1e6. Axes: the SDK's (+Y up); north is -Z,
// east +X (so a latlong map's centre column looks north, u = 0.75 east).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace ictinus::videosky {

// Sun position for a place and time.
struct SunPosition {
  float altitude_deg = 0.0f;         // above the horizon
  float azimuth_deg = 0.0f;          // from north, clockwise (east = 90)
  vec3 direction{0.0f, 1.0f, 0.0f};  // unit, SDK axes
};

// `day_of_year` 1..366, `solar_time_h` local apparent solar time in hours (12 = noon),
// `latitude_deg` positive north.
SunPosition sun_position(float latitude_deg, int day_of_year, float solar_time_h);

// Day of the year (1..366) of a date "YYYY-MM-DD"; nullopt-like error for a bad string.
Result<int> day_of_year(const std::string& date);

// Preetham's clear sky for sun direction `sun` (unit, above the horizon: the model
// is defined for sun zenith angles up to 90 deg) and turbidity T in [1.7, 10].
// sky_radiance() gives linear sRGB in kcd/m^2 for a view direction in the upper
// hemisphere (below the horizon: the horizon's value); the sun disk is not included.
class PreethamSky {
 public:
  PreethamSky(const vec3& sun, float turbidity);
  vec3 sky_radiance(const vec3& direction) const;
  float zenith_luminance() const { return zenith_Y_; }  // kcd/m^2
  // The sun disk's radiance (linear sRGB, kcd/m^2) after the atmosphere.
  vec3 sun_radiance() const { return sun_radiance_; }
  const vec3& sun() const { return sun_; }

 private:
  vec3 sun_;
  float theta_s_;
  float zenith_Y_, zenith_x_, zenith_y_;
  float perez_Y_[5], perez_x_[5], perez_y_[5];
  float norm_Y_, norm_x_, norm_y_;  // F(0, theta_s) per quantity
  vec3 sun_radiance_;
};

struct CloudOptions {
  float coverage = 0.5f;      // fraction of the sky covered, 0..1
  float sharpness = 4.0f;     // edge contrast of the density
  float height_m = 2000.0f;   // of the cloud plane
  float scale_m = 2000.0f;    // feature size of the largest noise octave
  vec2 wind_mps{3.0f, 1.0f};  // wind on the plane (x east, y south), m/s
  int octaves = 5;
  unsigned seed = 1;
};

struct DayOptions {
  int frames = 48;
  int width = 256;                  // latlong frame size: width x width / 2
  float latitude_deg = 37.97f;      // Athens
  std::string date = "2026-06-21";  // a summer day
  float start_solar_h = 16.0f;      // solar time of the first frame
  float interval_min = 1.0f;        // between frames (the talk's capture: one minute)
  float turbidity = 3.0f;
  CloudOptions clouds;
  int supersample = 3;  // per axis per texel, so the sun disk does not alias
  // Frame value = radiance in kcd/m^2 x output_scale. Half floats (EXR) top out at
  // 65504 and the sun is about 1e6 kcd/m^2: the default unit is 100 kcd/m^2, so the
  // sun is ~1e4 and a clear zenith ~0.05.
  float output_scale = 0.01f;
};

// One frame of the day at `time_s` seconds after the first frame: a latlong
// width x width/2 RGB HDR image, in kcd/m^2 x output_scale. The lower hemisphere is a dim ground (albedo 0.2
// times the sky's irradiance / pi). Precondition: options validated.
ImageF render_sky_frame(const DayOptions& options, float time_s);

// Validates options (positive sizes, frames >= 2, a parseable date, a sun above the
// horizon at every frame). Error subject: "generate".
Result<void> validate_day_options(const DayOptions& options);

// Renders every frame and writes DIR/frame_0000.exr ... (half-float EXR). Creates
// DIR. Returns the written paths. Errors: options, unwritable folder.
Result<std::vector<std::filesystem::path>> generate_day(const DayOptions& options, const std::filesystem::path& dir,
                                                        const Reporter& reporter = {});

}  // namespace ictinus::videosky
