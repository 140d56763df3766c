// ictinus/shlight/envmap.hpp: the environment-map layouts the SDK reads, with the
// direction and the exact solid angle of every texel. Runtime header: GLM and core.
//
// Axis convention (the SDK is right-handed and +Y up; "forward" is -Z, as for a
// default camera). Pixel (x, y) has its centre at u = (x + 0.5) / width,
// v = (y + 0.5) / height; rows run top to bottom.
//
//   kLatlong     equirectangular, 2:1. Top row +Y (zenith), bottom row -Y. The
//                centre column looks at -Z, u = 0.75 at +X, u = 0.25 at -X, the left
//                and right edges at +Z: seen from inside, not mirrored.
//                theta = pi v (from +Y), phi = 2 pi (u - 0.5),
//                d = (sin theta sin phi, cos theta, -sin theta cos phi).
//   kAngular     Debevec's light probe, 1:1: the centre looks at -Z (forward), image
//                right is +X, image up is +Y; the angle from -Z grows linearly with
//                the radius (pi at the circle's edge, which is +Z). Texels outside the
//                inscribed circle hold nothing.
//   kParaboloid  the upper hemisphere (the video sky's format), 1:1, seen from above as
//                a map: centre +Y (zenith), image right +X, image down +Z, the circle's
//                edge the horizon. (s, t) = (2u - 1, 2v - 1) = (x, z) / (1 + y): the
//                paraboloid map of Heidrich & Seidel 1998 (a stereographic projection).
//                The lower hemisphere is not in the map and counts as black.
//   kCube        a horizontal strip of six square faces, 6:1, in OpenGL's order
//                +X -X +Y -Y +Z -Z, each face as glTexImage2D takes it for
//                GL_TEXTURE_CUBE_MAP_POSITIVE_X + i (its first row at t = 0), so the
//                strip uploads face by face with no flips.
//
// Solid angles are exact: closed forms for latlong (a band of a sphere) and cube
// (the area of a projected rectangle, atan formula), and for the angular and
// paraboloid maps the integral of the mapping's Jacobian over the part of the texel
// inside the circle (2 x 2 Gauss-Legendre on whole texels, where the Jacobian is
// smooth; 16 x 16 sub-cells where the circle cuts the texel).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

namespace ictinus::shlight {

// HDR radiance as it is read (an environment map, a video sky's frame): negative
// values down to -max(kNegativeTolerance, kNegativeRelativeTolerance x the image's
// mean value) are clamped to 0 with a warning: lossy EXR compression undershoots
// near dark texels (the real Blender EXRs, DWAB, go down to -0.004 at means of 0.1
// to 1). More negative values are an error.
inline constexpr float kNegativeTolerance = 5e-3f;
inline constexpr float kNegativeRelativeTolerance = 1e-2f;

// The one check of HDR input, in place: 3 or 4 channels, finite values, none below
// the tolerance above; clamps tiny negatives to 0 and counts them (one warning
// through `reporter`). Errors name `subject` and the first bad texel.
inline Result<void> validate_radiance(ImageF& frame, std::string_view subject, const Reporter& reporter) {
  if (frame.empty()) return make_error(subject, "the frame is empty");
  if (frame.channels != 3 && frame.channels != 4)
    return make_error(subject, "radiance must be RGB or RGBA, got " + std::to_string(frame.channels) + " channels");
  double mean = 0.0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::isfinite(frame.at(x, y, c))) mean += frame.at(x, y, c);
  mean /= double(frame.width) * frame.height * 3;
  const float tolerance = std::max(kNegativeTolerance, kNegativeRelativeTolerance * float(mean));
  std::size_t clamped = 0;
  float most_negative = 0.0f;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float& v = frame.at(x, y, c);
        if (std::isfinite(v) && v >= 0.0f) continue;
        char buf[160];
        if (!std::isfinite(v)) {
          std::snprintf(buf, sizeof buf, "texel (%d, %d) channel %d is %s", x, y, c, std::isnan(v) ? "NaN" : "Inf");
          return make_error(subject, buf);
        }
        if (v < -tolerance) {
          std::snprintf(buf, sizeof buf, "texel (%d, %d) channel %d is negative (%g, below -%g): radiance cannot be", x,
                        y, c, double(v), double(tolerance));
          return make_error(subject, buf);
        }
        most_negative = std::min(most_negative, v);
        v = 0.0f;
        ++clamped;
      }
  if (clamped) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%zu slightly negative values (down to %g) clamped to 0", clamped,
                  double(most_negative));
    reporter.warn(std::string(subject) + ": " + buf);
  }
  return {};
}


enum class EnvLayout { kLatlong, kAngular, kParaboloid, kCube };

inline const char* to_string(EnvLayout layout) {
  switch (layout) {
    case EnvLayout::kLatlong:
      return "latlong";
    case EnvLayout::kAngular:
      return "angular";
    case EnvLayout::kParaboloid:
      return "paraboloid";
    case EnvLayout::kCube:
      return "cube";
  }
  return "?";
}

// "latlong" (or "equirectangular"), "angular" (or "probe"), "paraboloid", "cube".
inline std::optional<EnvLayout> parse_layout(std::string_view name) {
  if (name == "latlong" || name == "equirectangular") return EnvLayout::kLatlong;
  if (name == "angular" || name == "probe") return EnvLayout::kAngular;
  if (name == "paraboloid") return EnvLayout::kParaboloid;
  if (name == "cube") return EnvLayout::kCube;
  return std::nullopt;
}

// The width:height the layout requires (2, 1, 1, 6).
inline int layout_aspect(EnvLayout layout) {
  return layout == EnvLayout::kLatlong ? 2 : layout == EnvLayout::kCube ? 6 : 1;
}

// One-line description of the axis convention, for tools and file headers.
inline const char* axis_convention(EnvLayout layout) {
  switch (layout) {
    case EnvLayout::kLatlong:
      return "right-handed, +Y up; latlong: top row +Y, bottom row -Y, centre column -Z, u=0.75 +X, u=0.25 -X, "
             "left/right edges +Z";
    case EnvLayout::kAngular:
      return "right-handed, +Y up; angular probe: centre -Z, image right +X, image up +Y, circle edge +Z";
    case EnvLayout::kParaboloid:
      return "right-handed, +Y up; paraboloid: upper hemisphere, centre +Y, image right +X, image down +Z, circle "
             "edge the horizon";
    case EnvLayout::kCube:
      return "right-handed, +Y up; cube: horizontal strip of faces +X -X +Y -Y +Z -Z in OpenGL cube-map orientation";
  }
  return "?";
}

namespace detail {

inline vec3 latlong_direction(float u, float v) {
  const float theta = kPi * v, phi = 2.0f * kPi * (u - 0.5f);
  return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}
// (a, b) in [-1, 1]^2, b up.
inline vec3 angular_direction(float a, float b) {
  const float r = std::sqrt(a * a + b * b);
  if (r < 1e-12f) return {0.0f, 0.0f, -1.0f};
  const float theta = kPi * r, k = std::sin(theta) / r;
  return {a * k, b * k, -std::cos(theta)};
}
// (s, t) in [-1, 1]^2, t toward +Z.
inline vec3 paraboloid_direction(float s, float t) {
  const float q = s * s + t * t;
  return vec3(2.0f * s, 1.0f - q, 2.0f * t) / (1.0f + q);
}
// Face f (0..5, OpenGL order), (sc, tc) in [-1, 1]^2; not normalized.
inline vec3 cube_direction(int face, float sc, float tc) {
  switch (face) {
    case 0:
      return {1.0f, -tc, -sc};
    case 1:
      return {-1.0f, -tc, sc};
    case 2:
      return {sc, 1.0f, tc};
    case 3:
      return {sc, -1.0f, -tc};
    case 4:
      return {sc, -tc, 1.0f};
    default:
      return {-sc, -tc, -1.0f};
  }
}

// Solid angle of the cube-face rectangle from (0, 0) to (x, y) on the plane at
// distance 1: atan(xy / sqrt(x^2 + y^2 + 1)).
inline double cube_corner_area(double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); }

// Jacobian dw / dA of the disk layouts, with A measured in [-1, 1]^2.
inline double angular_jacobian(double a, double b) {
  const double r = std::sqrt(a * a + b * b);
  if (r >= 1.0) return 0.0;
  constexpr double pi = std::numbers::pi;
  if (r < 1e-9) return pi * pi;
  return pi * std::sin(pi * r) / r;
}
inline double paraboloid_jacobian(double s, double t) {
  const double q = s * s + t * t;
  if (q >= 1.0) return 0.0;
  return 4.0 / ((1.0 + q) * (1.0 + q));
}

// Integral of `jacobian` over [a0, a1] x [b0, b1] (inside the unit disk).
template <typename Jacobian>
double disk_texel_integral(double a0, double a1, double b0, double b1, Jacobian jacobian) {
  const double far_a = std::max(std::abs(a0), std::abs(a1)), far_b = std::max(std::abs(b0), std::abs(b1));
  const double near_a = a0 * a1 <= 0.0 ? 0.0 : std::min(std::abs(a0), std::abs(a1));
  const double near_b = b0 * b1 <= 0.0 ? 0.0 : std::min(std::abs(b0), std::abs(b1));
  if (near_a * near_a + near_b * near_b >= 1.0) return 0.0;  // wholly outside
  const double da = a1 - a0, db = b1 - b0;
  if (far_a * far_a + far_b * far_b <= 1.0) {  // wholly inside: 2-point Gauss-Legendre per axis
    // (exact for cubics; the Jacobians are smooth inside the disk, so the error on a
    // texel of width h is O(h^4) relative: below 1e-9 for a 256-texel map)
    constexpr double x = 0.57735026918962576;  // 1 / sqrt(3)
    double sum = 0.0;
    for (const double i : {-x, x})
      for (const double j : {-x, x}) sum += jacobian(a0 + 0.5 * da * (i + 1.0), b0 + 0.5 * db * (j + 1.0));
    return sum * 0.25 * da * db;
  }
  constexpr int kSub = 16;  // cut by the circle: midpoint rule on sub-cells, zero outside
  double sum = 0.0;
  for (int i = 0; i < kSub; ++i)
    for (int j = 0; j < kSub; ++j) sum += jacobian(a0 + da * (i + 0.5) / kSub, b0 + db * (j + 0.5) / kSub);
  return sum * da * db / (kSub * kSub);
}

}  // namespace detail

// Unit direction of the centre of texel (x, y) of a width x height map.
// Precondition: the size has the layout's aspect (see layout_aspect).
inline vec3 texel_direction(EnvLayout layout, int x, int y, int width, int height) {
  const float u = (float(x) + 0.5f) / float(width), v = (float(y) + 0.5f) / float(height);
  switch (layout) {
    case EnvLayout::kLatlong:
      return detail::latlong_direction(u, v);
    case EnvLayout::kAngular:
      return detail::angular_direction(2.0f * u - 1.0f, 1.0f - 2.0f * v);
    case EnvLayout::kParaboloid:
      return detail::paraboloid_direction(2.0f * u - 1.0f, 2.0f * v - 1.0f);
    case EnvLayout::kCube: {
      const int face = x / height;
      const float sc = 2.0f * (float(x - face * height) + 0.5f) / float(height) - 1.0f;
      return glm::normalize(detail::cube_direction(face, sc, 2.0f * v - 1.0f));
    }
  }
  return {0.0f, 1.0f, 0.0f};
}

// Solid angle (sr) that texel (x, y) covers; 0 for texels outside the circle of a
// disk layout. The texels of a map sum to 4 pi (2 pi for the paraboloid).
inline double texel_solid_angle(EnvLayout layout, int x, int y, int width, int height) {
  switch (layout) {
    case EnvLayout::kLatlong: {
      constexpr double pi = std::numbers::pi;
      const double t0 = pi * double(y) / height, t1 = pi * double(y + 1) / height;
      return 2.0 * pi / width * (std::cos(t0) - std::cos(t1));
    }
    case EnvLayout::kCube: {
      const int face = x / height, fx = x - face * height;
      const double x0 = 2.0 * fx / height - 1.0, x1 = 2.0 * (fx + 1) / height - 1.0;
      const double y0 = 2.0 * y / height - 1.0, y1 = 2.0 * (y + 1) / height - 1.0;
      using detail::cube_corner_area;
      return cube_corner_area(x0, y0) - cube_corner_area(x0, y1) - cube_corner_area(x1, y0) + cube_corner_area(x1, y1);
    }
    case EnvLayout::kAngular:
    case EnvLayout::kParaboloid: {
      const double a0 = 2.0 * x / width - 1.0, a1 = 2.0 * (x + 1) / width - 1.0;
      const double b0 = 2.0 * y / height - 1.0, b1 = 2.0 * (y + 1) / height - 1.0;
      return layout == EnvLayout::kAngular ? detail::disk_texel_integral(a0, a1, b0, b1, detail::angular_jacobian)
                                           : detail::disk_texel_integral(a0, a1, b0, b1, detail::paraboloid_jacobian);
    }
  }
  return 0.0;
}

// Latlong texture coordinates (u, v) in [0, 1] of unit direction d (the inverse of
// the latlong mapping above; u wraps at +Z).
inline vec2 latlong_uv(const vec3& d) {
  const float theta = std::acos(std::clamp(d.y, -1.0f, 1.0f));
  const float phi = std::atan2(d.x, -d.z);
  return {phi / (2.0f * kPi) + 0.5f, theta / kPi};
}

// The inverses: the unit direction at latlong (u, v) in [0, 1]^2, and at paraboloid
// (s, t) = (2u - 1, 2v - 1) in [-1, 1]^2 (any point: outside the circle, below the horizon).
inline vec3 latlong_direction(const vec2& uv) { return detail::latlong_direction(uv.x, uv.y); }
inline vec3 paraboloid_direction(const vec2& st) { return detail::paraboloid_direction(st.x, st.y); }

// Paraboloid texture coordinates of a direction in the upper hemisphere (d.y >= 0).
inline vec2 paraboloid_uv(const vec3& d) {
  const float k = 1.0f / (1.0f + d.y);
  return {0.5f * (d.x * k + 1.0f), 0.5f * (d.z * k + 1.0f)};
}

// Checks that `image` can be read as an environment map in `layout`: non-empty,
// 1, 3 or 4 channels, the layout's aspect (2:1, 1:1, 1:1, 6:1) and every value
// finite. The error names `subject` and the problem ("sky.exr: pixel (12, 40)
// channel 1 is NaN", "sky.exr: a latlong map must be 2:1, got 1000x600").
inline Result<void> validate_environment(const ImageF& image, EnvLayout layout, std::string_view subject = "image") {
  if (image.width <= 0 || image.height <= 0 || image.pixels.empty())
    return make_error(subject, "the environment map is empty (zero size)");
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    return make_error(subject, "an environment map needs 1, 3 or 4 channels, got " + std::to_string(image.channels));
  if (image.pixels.size() != std::size_t(image.width) * image.height * image.channels)
    return make_error(subject, "pixel array does not match " + std::to_string(image.width) + "x" +
                                   std::to_string(image.height) + "x" + std::to_string(image.channels));
  const int aspect = layout_aspect(layout);
  if (image.width != aspect * image.height)
    return make_error(subject, std::string("a ") + to_string(layout) + " map must be " + std::to_string(aspect) +
                                   ":1, got " + std::to_string(image.width) + "x" + std::to_string(image.height));
  const int colour_channels = image.channels == 4 ? 3 : image.channels;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < colour_channels; ++c) {
        const float v = image.at(x, y, c);
        if (!std::isfinite(v))
          return make_error(subject, "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                                         std::to_string(c) + " is " + (std::isnan(v) ? "NaN" : "infinite"));
      }
  return {};
}

}  // namespace ictinus::shlight
