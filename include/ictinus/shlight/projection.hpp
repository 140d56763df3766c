// ictinus/shlight/projection.hpp: SH projection of whole environment maps, and a
// brute-force irradiance reference. Tier shlight_bake; no GL.
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/sh.hpp>

#include <string_view>

namespace ictinus::shlight {

// The 9 RGB radiance coefficients of the map: sum over texels of
// L(texel) Y_lm(texel centre) solid_angle(texel), accumulated in double. A gray
// (1-channel) map gives equal channels; alpha is ignored. O(pixels), allocates nothing
// beyond a row of solid angles. Errors: as validate_environment.
Result<SH9Color> project_environment(const ImageF& image, EnvLayout layout, std::string_view subject = "image");

// The same sum without validation, for callers that have validated (and benchmarks).
SH9Color project_environment_unchecked(const ImageF& image, EnvLayout layout);

// Irradiance at unit normal n by direct integration over every texel:
// sum L(texel) max(0, dot(n, w)) solid_angle. The reference the SH approximation is
// tested against (R&H's bound: within a few percent for skies without a sun).
// Precondition: validate_environment(image, layout) succeeded. O(pixels) per normal.
vec3 integrate_irradiance(const ImageF& image, EnvLayout layout, const vec3& n);

}  // namespace ictinus::shlight
