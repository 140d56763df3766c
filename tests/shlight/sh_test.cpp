// SH math (sh.hpp), layouts (envmap.hpp) and projection (projection.hpp) against
// closed forms: the basis is orthonormal, texel solid angles sum to the sphere,
// constant, single-direction and clamped-cosine lighting give their analytic
// coefficients and irradiance to 1e-4, rotation and the shader's Cartesian form
// agree with direct evaluation, and bad images are refused with one clear error.
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sh.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

using namespace ictinus;
using namespace ictinus::shlight;

namespace {

constexpr double kSqrtPi = 1.7724538509055159;

// Fills an environment map with radiance f(direction) (independent of the layout
// code only through texel_direction, which the landmark test checks by hand).
template <typename F>
ImageF make_map(EnvLayout layout, int height, F f) {
  const int width = layout_aspect(layout) * height;
  ImageF image(width, height, 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const vec3 v = f(texel_direction(layout, x, y, width, height));
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = v[c];
    }
  return image;
}

constexpr EnvLayout kLayouts[] = {EnvLayout::kLatlong, EnvLayout::kAngular, EnvLayout::kParaboloid, EnvLayout::kCube};

vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  return glm::normalize(vec3(g(rng), g(rng), g(rng)));
}

SH9Color random_sh(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SH9Color sh;
  for (auto& v : sh.c) v = vec3(u(rng), u(rng), u(rng));
  return sh;
}

mat3 random_rotation(std::mt19937& rng) {
  const vec3 a = random_unit(rng);
  const vec3 b = glm::normalize(glm::cross(a, random_unit(rng)));
  return mat3(a, b, glm::cross(a, b));  // columns: orthonormal, det +1
}

TEST(ShBasis, IsOrthonormalOverTheSphere) {
  // Latlong quadrature with exact band solid angles, in double: independent of the projection code.
  const int w = 1024, h = 512;
  double gram[9][9] = {};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double omega = texel_solid_angle(EnvLayout::kLatlong, x, y, w, h);
      const SH9 b = sh_basis(texel_direction(EnvLayout::kLatlong, x, y, w, h));
      for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j) gram[i][j] += double(b[i]) * b[j] * omega;
    }
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) EXPECT_NEAR(gram[i][j], i == j ? 1.0 : 0.0, 1e-4) << i << "," << j;
}

TEST(ShBasis, MatchesRamamoorthiHanrahanConstants) {
  const SH9 z = sh_basis(vec3(0, 0, 1));
  EXPECT_NEAR(z[0], 0.282095f, 1e-6f);
  EXPECT_NEAR(z[2], 0.488603f, 1e-6f);
  EXPECT_NEAR(z[6], 0.315392f * 2.0f, 1e-6f);
  const float h = std::sqrt(0.5f);
  const SH9 xy = sh_basis(vec3(h, h, 0));
  EXPECT_NEAR(xy[4], 1.092548f * 0.5f, 1e-6f);
  EXPECT_NEAR(sh_basis(vec3(1, 0, 0))[8], 0.546274f, 1e-6f);
  EXPECT_NEAR(sh_basis(vec3(0, 1, 0))[1], 0.488603f, 1e-6f);  // (1,-1) is y
  EXPECT_NEAR(sh_basis(vec3(1, 0, 0))[3], 0.488603f, 1e-6f);  // (1, 1) is x
}

TEST(EnvLayouts, LandmarkTexelsLookWhereTheHeaderSays) {
  auto expect_dir = [](EnvLayout layout, int x, int y, int w, int h, vec3 expected, float tol) {
    const vec3 d = texel_direction(layout, x, y, w, h);
    EXPECT_LT(glm::length(d - expected), tol) << to_string(layout) << " texel " << x << "," << y;
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
  };
  // Latlong 8x4: the texel right of the centre looks near -Z (slightly +X), top row up.
  const float tol = 0.8f;  // texel centres of a coarse map are off the exact landmarks
  expect_dir(EnvLayout::kLatlong, 4, 2, 8, 4, vec3(0, 0, -1), tol);
  expect_dir(EnvLayout::kLatlong, 6, 2, 8, 4, vec3(1, 0, 0), tol);
  expect_dir(EnvLayout::kLatlong, 2, 2, 8, 4, vec3(-1, 0, 0), tol);
  expect_dir(EnvLayout::kLatlong, 0, 2, 8, 4, vec3(0, 0, 1), tol);
  expect_dir(EnvLayout::kLatlong, 3, 0, 8, 4, vec3(0, 1, 0), tol);
  // Exact landmarks on finer maps (texel centres hit them to within half a texel).
  expect_dir(EnvLayout::kLatlong, 767, 255, 1024, 512, vec3(1, 0, 0), 0.01f);
  expect_dir(EnvLayout::kAngular, 255, 255, 511, 511, vec3(0, 0, -1), 1e-5f);
  expect_dir(EnvLayout::kAngular, 510, 255, 511, 511, vec3(0, 0, 1), 0.02f);        // edge: +Z
  expect_dir(EnvLayout::kAngular, 255 + 128, 255, 511, 511, vec3(1, 0, 0), 0.02f);  // r = 1/2: +X
  expect_dir(EnvLayout::kAngular, 255, 255 - 128, 511, 511, vec3(0, 1, 0), 0.02f);  // up: +Y
  expect_dir(EnvLayout::kParaboloid, 255, 255, 511, 511, vec3(0, 1, 0), 1e-5f);
  expect_dir(EnvLayout::kParaboloid, 510, 255, 511, 511, vec3(1, 0, 0), 0.01f);  // right edge: +X horizon
  expect_dir(EnvLayout::kParaboloid, 255, 510, 511, 511, vec3(0, 0, 1), 0.01f);  // bottom edge: +Z horizon
  for (int face = 0; face < 6; ++face) {
    vec3 axis(0.0f);
    axis[face / 2] = face % 2 ? -1.0f : 1.0f;
    expect_dir(EnvLayout::kCube, face * 63 + 31, 31, 6 * 63, 63, axis, 1e-5f);
  }
  // OpenGL cube orientation: on +X, the top row (t = 0) is +Y and the left column (s = 0) is +Z.
  EXPECT_GT(texel_direction(EnvLayout::kCube, 31, 0, 6 * 63, 63).y, 0.6f);
  EXPECT_GT(texel_direction(EnvLayout::kCube, 0, 31, 6 * 63, 63).z, 0.6f);
}

TEST(EnvLayouts, LatlongUvInvertsTheMapping) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const vec3 d = random_unit(rng);
    const vec2 uv = latlong_uv(d);
    EXPECT_LT(glm::length(latlong_direction(uv) - d), 1e-5f);
    if (d.y > 0.0f) {
      const vec2 p = paraboloid_uv(d);
      EXPECT_LT(glm::length(paraboloid_direction(2.0f * p - 1.0f) - d), 1e-5f);
    }
  }
}

TEST(EnvLayouts, SolidAnglesSumToTheSphere) {
  for (const EnvLayout layout : kLayouts) {
    for (const int h : {64, 255}) {
      const int w = layout_aspect(layout) * h;
      double total = 0.0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) total += texel_solid_angle(layout, x, y, w, h);
      const double sphere = (layout == EnvLayout::kParaboloid ? 2.0 : 4.0) * std::numbers::pi;
      // Exact forms for latlong and cube; boundary texels of the disks by 16x16 sub-cells.
      const double tol = layout == EnvLayout::kLatlong || layout == EnvLayout::kCube ? 1e-9 : 2e-4;
      EXPECT_NEAR(total / sphere, 1.0, tol) << to_string(layout) << " " << w << "x" << h;
    }
  }
}

TEST(EnvLayouts, CubeTexelSolidAngleMatchesFineIntegration) {
  // One texel of a 4x4 face: the closed form against 200x200 midpoint integration of dA / r^3.
  const int h = 4;
  const double exact = texel_solid_angle(EnvLayout::kCube, 1, 0, 6 * h, h);
  double sum = 0.0;
  const int n = 200;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double s = -0.5 + 0.5 * (i + 0.5) / n, t = -1.0 + 0.5 * (j + 0.5) / n;
      sum += std::pow(1.0 + s * s + t * t, -1.5);
    }
  EXPECT_NEAR(exact, sum * 0.25 / (n * n), 1e-7);
}

TEST(EnvLayouts, DiskTexelSolidAnglesMatchFineIntegration) {
  // A texel near the rim (r ~ 0.9) of 64x64 angular and paraboloid maps against
  // 400x400 midpoint integration of the closed-form Jacobians
  // (angular: pi sin(pi r) / r, paraboloid: 4 / (1 + r^2)^2, in [-1, 1]^2 units).
  const int h = 64, x = 60, y = 32;
  constexpr double pi = std::numbers::pi;
  for (const EnvLayout layout : {EnvLayout::kAngular, EnvLayout::kParaboloid}) {
    double sum = 0.0;
    const int n = 400;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double a = 2.0 * (x + (i + 0.5) / n) / h - 1.0, b = 2.0 * (y + (j + 0.5) / n) / h - 1.0;
        const double r = std::sqrt(a * a + b * b);
        sum += layout == EnvLayout::kAngular ? pi * std::sin(pi * r) / r : 4.0 / ((1 + r * r) * (1 + r * r));
      }
    const double fine = sum * (2.0 / h) * (2.0 / h) / (n * n);
    EXPECT_NEAR(texel_solid_angle(layout, x, y, h, h) / fine, 1.0, 1e-6) << to_string(layout);
  }
}

TEST(ShProjection, ConstantSkyInEveryLayout) {
  const float radiance = 0.7f;
  for (const EnvLayout layout : kLayouts) {
    // Centre-point directions: O(h^2) error, except near the rim of the angular map
    // where a texel spans a wide range of directions; sizes chosen for 1e-4.
    const int height = layout == EnvLayout::kAngular ? 1024 : 256;
    const ImageF map = make_map(layout, height, [&](const vec3&) { return vec3(radiance); });
    const auto sh = project_environment(map, layout, "constant");
    ASSERT_TRUE(sh.ok()) << sh.error().message;
    const bool hemisphere = layout == EnvLayout::kParaboloid;
    // L00 = L * integral of Y00 = L * 4 pi / (2 sqrt(pi)) = 2 sqrt(pi) L (half for the hemisphere).
    EXPECT_NEAR((*sh)[0].x, (hemisphere ? kSqrtPi : 2.0 * kSqrtPi) * radiance, 2e-4) << to_string(layout);
    if (hemisphere) continue;  // a hemisphere has band-1 and band-2 terms
    for (int i = 1; i < 9; ++i) EXPECT_NEAR((*sh)[i].y, 0.0f, 1e-4f) << to_string(layout) << " coefficient " << i;
    // Irradiance of a uniform sky is pi L at every normal.
    std::mt19937 rng(1);
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(sh_irradiance(*sh, random_unit(rng)).z, kPi * radiance, 1e-3);
  }
}

TEST(ShProjection, UpwardCosineLobeInEveryLayout) {
  // L = max(0, w.y) lies in the upper hemisphere, so even the paraboloid map holds all
  // of it: each layout's directions and solid angles together must give the closed
  // form (sh_clamped_cosine, checked against R&H's numbers below).
  const SH9 expected = sh_clamped_cosine(vec3(0, 1, 0));
  for (const EnvLayout layout : kLayouts) {
    const int height = layout == EnvLayout::kAngular ? 1024 : 256;
    const ImageF map = make_map(layout, height, [](const vec3& d) { return vec3(std::max(d.y, 0.0f)); });
    const SH9Color sh = project_environment_unchecked(map, layout);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(sh[i].x, expected[i], 1e-4) << to_string(layout) << " coefficient " << i;
  }
}

TEST(ShProjection, SingleDirectionLightHasTheClampedCosineExpansion) {
  // A directional light of irradiance E from d: E(n) = E (1/4 + x/2 + 5/16 P2(x)), x = n.d,
  // from the addition theorem and A_l (the order-3 truncation of max(0, x)).
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const vec3 d = random_unit(rng), n = random_unit(rng);
    SH9Color sh;
    sh_add_direction(sh, d, vec3(2.0f, 1.0f, 0.5f), 1.0f);
    const float x = glm::dot(n, d);
    const float expected = 0.25f + 0.5f * x + 5.0f / 16.0f * 0.5f * (3.0f * x * x - 1.0f);
    const vec3 e = sh_irradiance(sh, n);
    EXPECT_NEAR(e.x, 2.0f * expected, 1e-4f);
    EXPECT_NEAR(e.z, 0.5f * expected, 1e-4f);
  }
}

TEST(ShProjection, ClampedCosineSkyHasItsClosedFormCoefficients) {
  // L(w) = max(0, w.z): L00 = sqrt(pi)/2, L10 = sqrt(pi/3), L20 = sqrt(5 pi)/8, the rest 0.
  const ImageF map = make_map(EnvLayout::kLatlong, 512, [](const vec3& d) { return vec3(std::max(d.z, 0.0f)); });
  const auto sh = project_environment(map, EnvLayout::kLatlong);
  ASSERT_TRUE(sh.ok());
  const double expected[9] = {kSqrtPi / 2, 0, std::sqrt(kPi / 3), 0, 0, 0, std::sqrt(5 * kPi) / 8, 0, 0};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR((*sh)[i].x, expected[i], 1e-4) << "coefficient " << i;
  const SH9 lobe = sh_clamped_cosine(vec3(0, 0, 1));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(lobe[i], expected[i], 1e-6) << "coefficient " << i;
  // The same lobe about +Y, projected from an image, equals the rotated closed form.
  const ImageF up = make_map(EnvLayout::kLatlong, 512, [](const vec3& d) { return vec3(std::max(d.y, 0.0f)); });
  const SH9 lobe_y = sh_clamped_cosine(vec3(0, 1, 0));
  const SH9Color projected = project_environment_unchecked(up, EnvLayout::kLatlong);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(projected[i].y, lobe_y[i], 1e-4) << "coefficient " << i;
}

TEST(ShCartesian, EqualsDirectEvaluation) {
  std::mt19937 rng(5);
  for (int k = 0; k < 50; ++k) {
    const SH9Color sh = random_sh(rng);
    const ShCartesian packed = sh_cartesian(sh);
    for (int j = 0; j < 10; ++j) {
      const vec3 n = random_unit(rng);
      const vec3 a = sh_evaluate(packed, n), b = sh_evaluate(sh, n);
      EXPECT_LT(glm::length(a - b), 1e-5f);
    }
  }
  // R&H's eq. 13 constants c1..c5 come out of the irradiance packing of unit coefficients.
  SH9Color unit;
  for (auto& v : unit.c) v = vec3(1.0f);
  const ShCartesian p = sh_cartesian(sh_irradiance_from_radiance(unit));
  EXPECT_NEAR(p.xx_yy.x, 0.429043f, 5e-6f);                  // c1 (published to 6 digits)
  EXPECT_NEAR(p.linear[0].x, 2 * 0.511664f, 5e-6f);          // 2 c2
  EXPECT_NEAR(p.quadratic[0].z, 0.743125f, 5e-6f);           // c3
  EXPECT_NEAR(p.linear[0].w, 0.886227f - 0.247708f, 5e-6f);  // c4 - c5
  EXPECT_NEAR(p.quadratic[0].x, 2 * 0.429043f, 5e-6f);       // 2 c1
}

TEST(ShRotation, RotatedCoefficientsEvaluateAtTheRotatedDirection) {
  std::mt19937 rng(9);
  for (int k = 0; k < 20; ++k) {
    const mat3 r = random_rotation(rng);
    const SH9Color sh = random_sh(rng);
    const SH9Color rotated = sh_rotate(sh_rotation(r), sh);
    for (int j = 0; j < 10; ++j) {
      const vec3 d = random_unit(rng);
      EXPECT_LT(glm::length(sh_evaluate(rotated, r * d) - sh_evaluate(sh, d)), 1e-4f);
    }
    // A light from d, rotated, is the light from R d: independent of the evaluation.
    const vec3 d = random_unit(rng);
    SH9Color from_d, from_rd;
    sh_add_direction(from_d, d, vec3(1.0f), 1.0f);
    sh_add_direction(from_rd, r * d, vec3(1.0f), 1.0f);
    const SH9Color turned = sh_rotate(sh_rotation(r), from_d);
    for (int i = 0; i < 9; ++i) EXPECT_LT(glm::length(turned[i] - from_rd[i]), 1e-5f) << "coefficient " << i;
  }
  const SH9Color sh = random_sh(rng);
  const SH9Color same = sh_rotate(sh_rotation(mat3(1.0f)), sh);
  for (int i = 0; i < 9; ++i) EXPECT_LT(glm::length(same[i] - sh[i]), 1e-5f);
}

TEST(ShWindow, FactorsAreSloansHanningAndLanczos) {
  EXPECT_FLOAT_EQ(sh_window_factor(ShWindow::kHanning, 0, 3.0f), 1.0f);
  EXPECT_NEAR(sh_window_factor(ShWindow::kHanning, 1, 3.0f), 0.75f, 1e-6f);
  EXPECT_NEAR(sh_window_factor(ShWindow::kHanning, 2, 3.0f), 0.25f, 1e-6f);
  EXPECT_NEAR(sh_window_factor(ShWindow::kLanczos, 1, 3.0f), std::sin(kPi / 3) / (kPi / 3), 1e-6f);
  EXPECT_NEAR(sh_window_factor(ShWindow::kLanczos, 2, 3.0f), std::sin(2 * kPi / 3) / (2 * kPi / 3), 1e-6f);
  // A single direction's radiance SH rings negative opposite the light; a window
  // damps the ringing (less negative minimum) and keeps band 0.
  SH9Color spike;
  sh_add_direction(spike, vec3(0, 1, 0), vec3(1.0f), 1.0f);
  auto minimum = [](const SH9Color& sh) {
    float m = 1e30f;
    std::mt19937 r(8);
    for (int i = 0; i < 2000; ++i) m = std::min(m, sh_evaluate(sh, random_unit(r)).x);
    return m;
  };
  for (const ShWindow window : {ShWindow::kHanning, ShWindow::kLanczos}) {
    SH9Color windowed = spike;
    sh_apply_window(windowed, window);
    EXPECT_LT(minimum(spike), 0.0f);
    EXPECT_GT(minimum(windowed), minimum(spike));
  }
  // Windowing keeps the average (band 0) and so the mean irradiance over the sphere.
  std::mt19937 rng(2);
  SH9Color sh = random_sh(rng);
  const vec3 dc = sh[0];
  sh_apply_window(sh, ShWindow::kHanning);
  EXPECT_EQ(sh[0], dc);
}

TEST(ShProjection, RejectsBadImagesWithOneClearError) {
  ImageF good = make_map(EnvLayout::kLatlong, 16, [](const vec3&) { return vec3(1.0f); });
  ASSERT_TRUE(project_environment(good, EnvLayout::kLatlong, "sky.exr").ok());
  auto expect_error = [](const Result<SH9Color>& r, const std::string& words) {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message.rfind("sky.exr: ", 0), 0u) << r.error().message;
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  };
  ImageF nan = good;
  nan.at(5, 3, 1) = std::numeric_limits<float>::quiet_NaN();
  expect_error(project_environment(nan, EnvLayout::kLatlong, "sky.exr"), "pixel (5, 3) channel 1 is NaN");
  ImageF inf = good;
  inf.at(0, 0, 2) = std::numeric_limits<float>::infinity();
  expect_error(project_environment(inf, EnvLayout::kLatlong, "sky.exr"), "infinite");
  expect_error(project_environment(ImageF(), EnvLayout::kLatlong, "sky.exr"), "zero size");
  expect_error(project_environment(good, EnvLayout::kCube, "sky.exr"), "cube map must be 6:1, got 32x16");
  expect_error(project_environment(ImageF(8, 4, 2), EnvLayout::kLatlong, "sky.exr"), "2");
  EXPECT_FALSE(parse_layout("spherical").has_value());
  EXPECT_EQ(parse_layout("paraboloid"), EnvLayout::kParaboloid);
}

}  // namespace
