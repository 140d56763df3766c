// ictinus/shadows/pcf.hpp: the percentage-closer filter's kernels and depth bias,
// as the resolve shader (shaders/shadows/pcf.glsl) uses them. Runtime header:
// GLM + core only. The kernels are built once, on first use (a function-local
// static), and never allocate afterwards.
//
// PCF (Reeves, Salesin & Cook, "Rendering Antialiased Shadows with Depth Maps",
// SIGGRAPH 1987): the shadow factor is the fraction of depth comparisons that pass
// over a small footprint. The talk ("Shadow mapping PCF") takes 1, 4 or 16 taps on
// a Poisson disk rotated per pixel by a noise texture, which turns banding into
// noise (the resolve rotates per light-space cell of the surface instead, so that
// a moving camera sees the same disk at a point); every tap is itself a bilinear
// 2x2 hardware comparison.
//
// Depth bias: the receiver-plane depth of each tap comes from the receiver's normal
// (for a planar receiver, exactly the depth its plane has under that tap: Isidoro,
// "Shadow Mapping: GPU-based Tips and Techniques", GDC 2006), and a slope-scaled
// bias covers what remains: the depth the receiver's slope spans across a texel,
// which the map quantises.
#pragma once

#include <ictinus/core/hash.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>

namespace ictinus::shadows {

// The tap counts the filter supports.
inline constexpr int kTapCounts[] = {1, 4, 16};
inline constexpr bool supported_tap_count(int taps) { return taps == 1 || taps == 4 || taps == 16; }

// Amortized filtering takes kAmortizedTaps taps a frame: frame k uses the
// subset poisson_disk(16)[4 * (k % 4) .. 4 * (k % 4) + 3], so four frames cover the
// whole 16-tap disk.
inline constexpr int kAmortizedTaps = 4;
inline constexpr int kAmortizedSubsets = 16 / kAmortizedTaps;

namespace detail {

using ictinus::hash32;
using ictinus::unit_float;

// The distance between neighbours of n points packed hexagonally over the unit
// disk's area: an upper bound (for large n) on any kernel's minimum distance.
inline float hexagonal_distance(int n) { return std::sqrt(2.0f * kPi / (std::sqrt(3.0f) * float(n))); }

template <std::size_t N>
struct Disk {
  std::array<vec2, N> taps{};
  float min_distance = 0.0f;
};

// Dart throwing in the unit disk (Cook, "Stochastic Sampling in Computer Graphics",
// 1986) with a fixed seed: candidates closer than `r` to an accepted tap are
// rejected; when 2000 candidates in a row fail, start over with r 3% smaller.
template <std::size_t N>
Disk<N> dart_throw(std::uint32_t seed) {
  Disk<N> d;
  float r = 0.8f * hexagonal_distance(int(N));
  std::uint32_t counter = seed * 0x9E3779B9U;
  for (;;) {
    std::size_t accepted = 0;
    int failures = 0;
    while (accepted < N && failures < 2000) {
      // Two statements: the order of x and y must not be up to the compiler.
      const float x = 2.0f * unit_float(hash32(counter++)) - 1.0f;
      const float y = 2.0f * unit_float(hash32(counter++)) - 1.0f;
      const vec2 candidate(x, y);
      bool ok = glm::dot(candidate, candidate) <= 1.0f;
      for (std::size_t i = 0; ok && i < accepted; ++i) ok = glm::distance(candidate, d.taps[i]) >= r;
      if (ok) {
        d.taps[accepted++] = candidate;
        failures = 0;
      } else {
        ++failures;
      }
    }
    if (accepted == N) break;
    r *= 0.97f;
  }
  d.min_distance = r;
  return d;
}

// The 16 taps reordered so that each consecutive group of four has one tap in
// each quarter of the angle order around the centre: every amortized subset
// spans the whole disk, not one side of it.
inline Disk<16> interleaved_16() {
  Disk<16> d = dart_throw<16>(16);
  std::array<vec2, 16> sorted = d.taps;
  std::sort(sorted.begin(), sorted.end(),
            [](const vec2& a, const vec2& b) { return std::atan2(a.y, a.x) < std::atan2(b.y, b.x); });
  for (int i = 0; i < 16; ++i) d.taps[(i % 4) * 4 + i / 4] = sorted[i];
  return d;
}

}  // namespace detail

// The Poisson-disk kernel of `taps` (1, 4 or 16) points in the unit disk: the
// 1-tap kernel is the centre; the others are deterministic (the same on every run
// and machine) with every pair at least poisson_min_distance(taps) apart. Scale by
// the filter radius (texels) and rotate per pixel. An unsupported count gives an
// empty span. The 16-tap kernel is ordered for amortization (see kAmortizedTaps).
inline std::span<const vec2> poisson_disk(int taps) {
  static const std::array<vec2, 1> one{vec2(0.0f)};
  static const detail::Disk<4> four = detail::dart_throw<4>(4);
  static const detail::Disk<16> sixteen = detail::interleaved_16();
  switch (taps) {
    case 1:
      return one;
    case 4:
      return four.taps;
    case 16:
      return sixteen.taps;
    default:
      return {};
  }
}

// The smallest distance between two taps of poisson_disk(taps) (0 for 1 tap or an
// unsupported count): at least half the hexagonal-packing distance by construction.
inline float poisson_min_distance(int taps) {
  auto disk = poisson_disk(taps);
  float d = 0.0f;
  for (std::size_t i = 0; i < disk.size(); ++i)
    for (std::size_t j = i + 1; j < disk.size(); ++j) {
      const float dij = glm::distance(disk[i], disk[j]);
      d = d == 0.0f ? dij : std::min(d, dij);
    }
  return d;
}

// Fills `out` (row-major, width x height) with rotations (cos a, sin a) at angles
// from a deterministic hash of (index, seed): the noise texture the resolve tiles
// over light space. Uniform in angle; unit length.
inline void rotation_noise(std::span<vec2> out, std::uint32_t seed = 1) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float a =
        2.0f * kPi * detail::unit_float(detail::hash32(std::uint32_t(i) * 0x9E3779B9U ^ detail::hash32(seed)));
    out[i] = {std::cos(a), std::sin(a)};
  }
}

// Receiver-side depth bias, in shadow-map texels of world distance.
struct DepthBias {
  float constant_texels = 0.5f;  // depth offset of this many texel widths, whatever the slope
  float slope_texels = 1.5f;     // plus this many texels times the receiver's depth slope (the 2x2 bilinear footprint)
  float max_slope = 60.0f;       // slopes clamp here (a receiver 89 degrees from facing the light)
};

// What the resolve compares against at each tap: the receiver's window depth plus
// `gradient` dot (tap offset in texels), minus `bias` (all in window depth, 0..1
// over LightFit::depth_range).
struct ReceiverPlane {
  vec2 gradient{0.0f};  // window depth per texel of offset, along light-space x and y
  float bias = 0.0f;
};

// The receiver plane of a surface with unit normal `light_normal` (in light space,
// i.e. mat3(LightFit::view) * world normal; +z faces the sun). For the plane
// n·(q - p) = 0 the depth along the light, -z, changes by (n.x dx + n.y dy) / n.z.
// A surface facing away from the sun (n.z <= 0) gets the clamped slope: it is in its
// own shadow anyway.
inline ReceiverPlane receiver_plane(const DepthBias& bias, const vec3& light_normal, float texel_world,
                                    float depth_range) {
  const float nz = std::max(light_normal.z, 1e-4f);
  vec2 slope = vec2(light_normal.x, light_normal.y) / nz;  // world depth per world unit
  const float length = glm::length(slope);
  if (length > bias.max_slope) slope *= bias.max_slope / length;
  const float to_window = texel_world / depth_range;  // window depth per texel of world distance
  return {slope * to_window, (bias.constant_texels + bias.slope_texels * std::min(length, bias.max_slope)) * to_window};
}

}  // namespace ictinus::shadows
