// ictinus/shlight/sh.hpp: real spherical harmonics of order 3 (bands l = 0, 1, 2:
// 9 coefficients per colour channel) for diffuse lighting from environment maps.
// Runtime header: GLM and core only, allocation-free, usable by any engine.
//
// Basis. The real basis in Cartesian form of Ramamoorthi & Hanrahan, "An Efficient
// Representation for Irradiance Environment Maps" (SIGGRAPH 2001), eq. 3, written
// in the SDK's own coordinates (right-handed, +Y up) with no Condon-Shortley phase:
//
//   index  (l, m)   Y_lm(x, y, z) for a unit direction (x, y, z)
//     0    (0, 0)   1 / (2 sqrt(pi))                  = 0.282095
//     1    (1,-1)   sqrt(3) / (2 sqrt(pi)) * y        = 0.488603 y
//     2    (1, 0)   sqrt(3) / (2 sqrt(pi)) * z
//     3    (1, 1)   sqrt(3) / (2 sqrt(pi)) * x
//     4    (2,-2)   sqrt(15) / (2 sqrt(pi)) * x y     = 1.092548 x y
//     5    (2,-1)   sqrt(15) / (2 sqrt(pi)) * y z
//     6    (2, 0)   sqrt(5) / (4 sqrt(pi)) * (3 z^2 - 1) = 0.315392 (3 z^2 - 1)
//     7    (2, 1)   sqrt(15) / (2 sqrt(pi)) * x z
//     8    (2, 2)   sqrt(15) / (4 sqrt(pi)) * (x^2 - y^2) = 0.546274 (x^2 - y^2)
//
// So the m = 0 functions have their pole on +Z (a horizontal axis in the SDK), as in
// the paper: the basis spans the same space whatever the axis, and keeping R&H's
// formulas lets their published coefficients and constants be used as they are.
// The order of the coefficients, (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1), (2,0),
// (2,1), (2,2), is the order of `ictinus-sh project`'s output.
//
// Units. Radiance coefficients L_lm are the projection of radiance L(w) (whatever
// unit the image holds, W sr^-1 m^-2 for a calibrated HDR) on the basis:
// L_lm = integral of L(w) Y_lm(w) dw over the sphere. Irradiance E(n) (W m^-2) at a
// surface with normal n is the cosine-weighted integral of L over the hemisphere
// around n; R&H show E_lm = A_l L_lm with A0 = pi, A1 = 2 pi / 3, A2 = pi / 4.
// A Lambertian surface of albedo rho leaves radiance rho E / pi.
#pragma once

#include <ictinus/shlight/shlight_blocks.h>
#include <ictinus/core/math.hpp>

#include <array>
#include <cmath>
#include <cstddef>

namespace ictinus::shlight {

inline constexpr int kShCoefficients = 9;

// One channel: 9 coefficients in the order above.
struct SH9 {
  std::array<float, kShCoefficients> c{};

  float& operator[](std::size_t i) { return c[i]; }
  float operator[](std::size_t i) const { return c[i]; }
};

// RGB: one vec3 per coefficient (x = red, y = green, z = blue).
struct SH9Color {
  std::array<vec3, kShCoefficients> c{};

  vec3& operator[](std::size_t i) { return c[i]; }
  const vec3& operator[](std::size_t i) const { return c[i]; }

  SH9 channel(int k) const {
    SH9 s;
    for (int i = 0; i < kShCoefficients; ++i) s[i] = c[i][k];
    return s;
  }
  SH9Color& operator+=(const SH9Color& o) {
    for (int i = 0; i < kShCoefficients; ++i) c[i] += o.c[i];
    return *this;
  }
  SH9Color& operator-=(const SH9Color& o) {
    for (int i = 0; i < kShCoefficients; ++i) c[i] -= o.c[i];
    return *this;
  }
  SH9Color& operator*=(float s) {
    for (auto& v : c) v *= s;
    return *this;
  }
  friend SH9Color operator+(SH9Color a, const SH9Color& b) { return a += b; }
  friend SH9Color operator-(SH9Color a, const SH9Color& b) { return a -= b; }
  friend SH9Color operator*(SH9Color a, float s) { return a *= s; }
};

// Band (l) of each coefficient index.
inline constexpr std::array<int, kShCoefficients> kShBand{0, 1, 1, 1, 2, 2, 2, 2, 2};

// Normalization constants of the basis (see the table above).
inline constexpr float kShY00 = 0.28209479177387814f;  // 1 / (2 sqrt(pi))
inline constexpr float kShY1 = 0.48860251190291992f;   // sqrt(3) / (2 sqrt(pi))
inline constexpr float kShY2a = 1.0925484305920792f;   // sqrt(15) / (2 sqrt(pi))
inline constexpr float kShY20 = 0.31539156525252005f;  // sqrt(5) / (4 sqrt(pi))
inline constexpr float kShY22 = 0.54627421529603959f;  // sqrt(15) / (4 sqrt(pi))

// The clamped-cosine convolution constants A_l of R&H 2001, eq. 8.
inline constexpr float kShA0 = kPi;
inline constexpr float kShA1 = 2.0f * kPi / 3.0f;
inline constexpr float kShA2 = kPi / 4.0f;
inline constexpr std::array<float, 3> kShCosineLobe{kShA0, kShA1, kShA2};

// The 9 basis functions at unit direction `d` (not normalized here: pass a unit vector).
inline SH9 sh_basis(const vec3& d) {
  SH9 y;
  y[0] = kShY00;
  y[1] = kShY1 * d.y;
  y[2] = kShY1 * d.z;
  y[3] = kShY1 * d.x;
  y[4] = kShY2a * d.x * d.y;
  y[5] = kShY2a * d.y * d.z;
  y[6] = kShY20 * (3.0f * d.z * d.z - 1.0f);
  y[7] = kShY2a * d.x * d.z;
  y[8] = kShY22 * (d.x * d.x - d.y * d.y);
  return y;
}

// sum_i sh[i] Y_i(d): the function the coefficients represent, at unit direction d.
inline float sh_evaluate(const SH9& sh, const vec3& d) {
  const SH9 y = sh_basis(d);
  float sum = 0.0f;
  for (int i = 0; i < kShCoefficients; ++i) sum += sh[i] * y[i];
  return sum;
}
inline vec3 sh_evaluate(const SH9Color& sh, const vec3& d) {
  const SH9 y = sh_basis(d);
  vec3 sum(0.0f);
  for (int i = 0; i < kShCoefficients; ++i) sum += sh[i] * y[i];
  return sum;
}

// Adds radiance `value` arriving from unit direction `d` over solid angle
// `solid_angle` (sr): the quadrature step of every projection. A directional light
// of irradiance E (measured perpendicular to it) is add_direction(sh, d, E, 1).
inline void sh_add_direction(SH9Color& sh, const vec3& d, const vec3& value, float solid_angle) {
  const SH9 y = sh_basis(d);
  for (int i = 0; i < kShCoefficients; ++i) sh[i] += value * (y[i] * solid_angle);
}

// Irradiance coefficients from radiance coefficients: E_lm = A_l L_lm (R&H 2001).
inline SH9Color sh_irradiance_from_radiance(const SH9Color& radiance) {
  SH9Color e;
  for (int i = 0; i < kShCoefficients; ++i) e[i] = radiance[i] * kShCosineLobe[kShBand[i]];
  return e;
}

// Irradiance (same unit as the radiance times sr) at a surface of unit normal n,
// from radiance coefficients. Divide by pi for the outgoing radiance of a white
// Lambertian surface.
inline vec3 sh_irradiance(const SH9Color& radiance, const vec3& n) {
  return sh_evaluate(sh_irradiance_from_radiance(radiance), n);
}

// The SH of a clamped cosine lobe max(0, dot(axis, w)) scaled by `scale`: a
// zonal function, rotated to `axis`. Useful as an analytic sky and for tests.
// Coefficients: sqrt(pi)/2, sqrt(pi/3) (band 1 along axis), sqrt(5 pi)/8 (band 2).
inline SH9 sh_clamped_cosine(const vec3& axis, float scale = 1.0f) {
  // A zonal function with coefficients z_l rotates to sqrt(4 pi / (2l+1)) z_l Y_lm(axis).
  const float z0 = std::sqrt(kPi) / 2.0f, z1 = std::sqrt(kPi / 3.0f), z2 = std::sqrt(5.0f * kPi) / 8.0f;
  const float k0 = std::sqrt(4.0f * kPi) * z0, k1 = std::sqrt(4.0f * kPi / 3.0f) * z1,
              k2 = std::sqrt(4.0f * kPi / 5.0f) * z2;
  const SH9 y = sh_basis(axis);
  SH9 s;
  for (int i = 0; i < kShCoefficients; ++i) s[i] = scale * y[i] * (kShBand[i] == 0 ? k0 : kShBand[i] == 1 ? k1 : k2);
  return s;
}

// Windows that damp the higher band against ringing (Sloan, "Stupid Spherical
// Harmonics (SH) Tricks", GDC 2008, section "Windowing"): coefficient band l is
// multiplied by sigma_l, with `width` w > 2 (larger: milder). kNone leaves them.
enum class ShWindow { kNone, kHanning, kLanczos };

inline float sh_window_factor(ShWindow window, int band, float width) {
  if (band == 0 || window == ShWindow::kNone) return 1.0f;
  const float x = kPi * float(band) / width;
  if (window == ShWindow::kHanning) return band >= width ? 0.0f : 0.5f * (1.0f + std::cos(x));
  return std::sin(x) / x;  // Lanczos sigma factor
}

// Multiplies each band by its window factor. `width` defaults to 3 (order + 0):
// Hanning gives (1, 0.75, 0.25), Lanczos (1, 0.827, 0.413).
inline void sh_apply_window(SH9Color& sh, ShWindow window, float width = 3.0f) {
  for (int i = 0; i < kShCoefficients; ++i) sh[i] *= sh_window_factor(window, kShBand[i], width);
}

// Rotation. The coefficients of the rotated function f'(w) = f(R^T w) are
// M c, with M block diagonal: 1 for band 0, a 3x3 block for band 1 (R itself, with
// rows and columns in the basis order y, z, x) and a 5x5 block for band 2. The 5x5
// block is found by evaluation at five fixed directions n_k whose basis matrix
// A (A_kj = Y_2j(n_k)) is invertible: A c' = B c with B_kj = Y_2j(R^T n_k), so the
// block is A^-1 B (the approach of Sloan's "Efficient Spherical Harmonic Evaluation",
// JCGT 2013, and of Kautz, Sloan and Snyder's "zonal" rotation, in its plain form).
struct ShRotation {
  mat3 band1{1.0f};                             // in basis order: row/col 0 = y, 1 = z, 2 = x
  std::array<std::array<float, 5>, 5> band2{};  // [row][col], coefficients 4..8
};

namespace detail {
inline void sh_band2(const vec3& d, float* out) {
  out[0] = kShY2a * d.x * d.y;
  out[1] = kShY2a * d.y * d.z;
  out[2] = kShY20 * (3.0f * d.z * d.z - 1.0f);
  out[3] = kShY2a * d.x * d.z;
  out[4] = kShY22 * (d.x * d.x - d.y * d.y);
}
inline const std::array<vec3, 5>& sh_rotation_directions() {
  static const float h = std::sqrt(0.5f);
  static const std::array<vec3, 5> dirs{vec3(1, 0, 0), vec3(0, 0, 1), vec3(h, h, 0), vec3(h, 0, h), vec3(0, h, h)};
  return dirs;
}
// A^-1 for the directions above, by Gauss-Jordan elimination with partial pivoting
// (computed once; A is well conditioned).
inline const std::array<std::array<double, 5>, 5>& sh_rotation_inverse() {
  static const std::array<std::array<double, 5>, 5> inverse = [] {
    double a[5][10] = {};
    for (int k = 0; k < 5; ++k) {
      float row[5];
      sh_band2(sh_rotation_directions()[k], row);
      for (int j = 0; j < 5; ++j) a[k][j] = row[j];
      a[k][5 + k] = 1.0;
    }
    for (int col = 0; col < 5; ++col) {
      int pivot = col;
      for (int r = col + 1; r < 5; ++r)
        if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
      for (int j = 0; j < 10; ++j) std::swap(a[col][j], a[pivot][j]);
      const double p = a[col][col];
      for (int j = 0; j < 10; ++j) a[col][j] /= p;
      for (int r = 0; r < 5; ++r)
        if (r != col) {
          const double f = a[r][col];
          for (int j = 0; j < 10; ++j) a[r][j] -= f * a[col][j];
        }
    }
    std::array<std::array<double, 5>, 5> inv{};
    for (int r = 0; r < 5; ++r)
      for (int j = 0; j < 5; ++j) inv[r][j] = a[r][5 + j];
    return inv;
  }();
  return inverse;
}
}  // namespace detail

// The SH rotation for rotation matrix `r` (orthonormal, det +1): rotating the
// lighting by r, so that sh_evaluate(sh_rotate(rot, sh), r * d) == sh_evaluate(sh, d).
inline ShRotation sh_rotation(const mat3& r) {
  ShRotation rot;
  // Band 1: Y_1 = k (y, z, x), so in basis order the block is R with axes permuted.
  constexpr int axis[3] = {1, 2, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot.band1[j][i] = r[axis[j]][axis[i]];  // GLM: m[col][row]
  const mat3 rt = glm::transpose(r);
  float b[5][5];
  for (int k = 0; k < 5; ++k) detail::sh_band2(rt * detail::sh_rotation_directions()[k], b[k]);
  const auto& inv = detail::sh_rotation_inverse();
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      double sum = 0.0;
      for (int k = 0; k < 5; ++k) sum += inv[i][k] * b[k][j];
      rot.band2[i][j] = float(sum);
    }
  return rot;
}

inline SH9Color sh_rotate(const ShRotation& rot, const SH9Color& sh) {
  SH9Color out;
  out[0] = sh[0];
  for (int i = 0; i < 3; ++i) {
    vec3 sum(0.0f);
    for (int j = 0; j < 3; ++j) sum += rot.band1[j][i] * sh[1 + j];  // band1[col][row]
    out[1 + i] = sum;
  }
  for (int i = 0; i < 5; ++i) {
    vec3 sum(0.0f);
    for (int j = 0; j < 5; ++j) sum += rot.band2[i][j] * sh[4 + j];
    out[4 + i] = sum;
  }
  return out;
}

// Cartesian evaluation for shaders (Sloan, "Stupid SH Tricks", appendix 10; R&H
// 2001 eq. 13): with n = (x, y, z, 1), per channel
//   f(n) = dot(linear, n) + dot(quadratic, (xy, yz, zz, zx)) + xx_yy * (x^2 - y^2),
// three dot products and a multiply-add per channel (the talk's "12 instructions").
// The same struct packs radiance (sky colour in a direction) or irradiance.
// Layout: std140, 7 vec4s: ShCartesian, defined once for C++ and GLSL in
// <ictinus/shlight/shlight_blocks.h> (shaders/shlight/shlight_blocks.h).

// Packs `sh` (any function: radiance, or irradiance from sh_irradiance_from_radiance)
// so that the Cartesian form equals sh_evaluate(sh, n) for unit n.
inline ShCartesian sh_cartesian(const SH9Color& sh) {
  ShCartesian p{};
  for (int k = 0; k < 3; ++k) {
    p.linear[k] = vec4(kShY1 * sh[3][k], kShY1 * sh[1][k], kShY1 * sh[2][k], kShY00 * sh[0][k] - kShY20 * sh[6][k]);
    p.quadratic[k] = vec4(kShY2a * sh[4][k], kShY2a * sh[5][k], 3.0f * kShY20 * sh[6][k], kShY2a * sh[7][k]);
    p.xx_yy[k] = kShY22 * sh[8][k];
  }
  return p;
}

// The Cartesian form on the CPU: what the shader computes, in the same order.
inline vec3 sh_evaluate(const ShCartesian& p, const vec3& n) {
  const vec4 n1(n, 1.0f);
  const vec4 q(n.x * n.y, n.y * n.z, n.z * n.z, n.z * n.x);
  const float c = n.x * n.x - n.y * n.y;
  vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = glm::dot(p.linear[k], n1) + glm::dot(p.quadratic[k], q) + p.xx_yy[k] * c;
  return out;
}

}  // namespace ictinus::shlight
