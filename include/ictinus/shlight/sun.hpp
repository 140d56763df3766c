// ictinus/shlight/sun.hpp: the sun of an HDR latlong sky, as a directional light,
// and the sky's SH with the sun taken out so it is not counted twice (the talk:
// "per frame sun color, intensity and position extracted from skybox").
// Tier shlight_bake; no GL.
//
// Method. Luminance (Rec. 709 weights) is box-filtered 3x3 (hot pixels and sensor
// noise do not make a sun); its peak seeds a region grown over connected texels
// (4-neighbours, wrapping in longitude) brighter than
//   background + threshold * (peak - background),
// within max_radius of the peak, where background is the median luminance of the
// upper hemisphere. The texels just outside the region (a ring one region-radius
// wide) give the sky behind the sun; the sun is the excess over it:
//   irradiance (RGB, perpendicular to the sun) = sum (L - L_behind) solid_angle,
//   direction = excess-luminance-weighted centroid of the region's directions.
// A cloud over part of the disk moves the centroid by at most the disk's radius; a
// sun wholly behind clouds leaves a broad dim region whose excess is small (and
// `distinct` false), which is what it should contribute as a directional light.
// The sky without the sun is the map with the region filled by L_behind.
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/shlight/lighting.hpp>
#include <ictinus/shlight/sh.hpp>

#include <string_view>

namespace ictinus::shlight {

struct SunOptions {
  float threshold = 0.1f;         // of (peak - background), above background: the region's edge
  float max_radius_deg = 8.0f;    // the region never reaches farther than this from the peak
  float distinct_ratio = 100.0f;  // peak / background at and above which the sun is "distinct"
};

// Finds the sun in a latlong (2:1) HDR sky. Shading then uses
// E(n) = sh_irradiance(sky_without_sun, n) + sun.irradiance * max(0, dot(n, sun.direction)).
// Errors: as validate_environment (NaN/Inf, zero size, not 2:1, channels), and a sky
// with no light at all (peak luminance 0). O(pixels).
Result<SunExtraction> extract_sun(const ImageF& latlong, const SunOptions& options = {},
                                  std::string_view subject = "sky");

}  // namespace ictinus::shlight
