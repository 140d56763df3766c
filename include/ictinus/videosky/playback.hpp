// ictinus/videosky/playback.hpp: the per-texel math of video-sky playback (the
// talk's slides "Preprocessing: Range Reduction" through "Video Playback"), as a
// runtime header: GLM, core and shlight's SH only, allocation-free. The shader
// shaders/videosky/videosky.glsl mirrors every function here, in the same order,
// and `ictinus-sky decode` uses these functions as the CPU reference.
//
// Storage. Frame i is a paraboloid map of the upper hemisphere (shlight::EnvLayout::
// kParaboloid: centre +Y, image right +X, image down +Z). Its HDR radiance L is
// stored range-reduced: the ratio r = L / max(SH_i(d), floor_i) (SH_i the frame's
// order-3 radiance SH, floor_i > 0 so the ratio stays bounded where SH rings
// negative) is encoded per channel on a log scale into [0, 1]:
//   q = (log2 r - log_lo_i) / (log_hi_i - log_lo_i),
// quantized to 8 bits and compressed by a video codec. The log scale gives every
// texel the same relative precision (an 8-bit step is a factor 2^((hi-lo)/255)).
// Texels outside the paraboloid's circle hold the value at the horizon in the same
// direction of the map, so the codec sees no edge and bilinear filtering at the
// horizon stays inside the sky.
//
// Sun. Where the frame has a distinct sun (shlight::extract_sun), the sun is taken
// out before range reduction (its region filled with the sky behind it) and comes
// back as a disk of `sun_radius_deg` with radiance sun_irradiance / disk solid angle,
// added at the output direction: the sun would otherwise stretch the log range by
// ~10 stops (a 30x coarser 8-bit step) for a handful of texels.
//
// Flow. flow_i, a grid x grid field of (du, dv) in texture units, says where a
// feature at uv in frame i is in frame i+1: frame_{i+1}(uv + flow) ~ frame_i(uv).
// At time i + t (t in [0, 1)):
//   f  = flow_i(uv) * flow_attenuation(d(uv), sun)       (sun: no warp near it)
//   La = frame_i    (uv - t f)       * SH_i   at that texel's direction
//   Lb = frame_{i+1}(uv + (1 - t) f) * SH_i+1 at that texel's direction
//   L  = mix(La + sun_i(d), Lb + sun_i+1(d), t)     (d: the output direction)
// Samples are bilinear on the encoded q (as the GPU filters the 8-bit texture),
// then decoded: the same order on CPU and GPU.
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/sh.hpp>

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

namespace ictinus::videosky {

// What playback needs of one frame besides its pixels (the sidecar's record).
struct FrameParams {
  shlight::SH9Color sh;                  // radiance SH of the frame's upper hemisphere (lower: black)
  float floor = 1e-3f;                   // lower bound of the SH divisor (radiance units)
  float log_lo = -4.0f;                  // log2 of the ratio that q = 0 encodes
  float log_hi = 4.0f;                   // log2 of the ratio that q = 1 encodes (> log_lo)
  vec3 sun_direction{0.0f, 1.0f, 0.0f};  // unit, toward the sun (shlight::Sun)
  vec3 sun_irradiance{0.0f};             // RGB, perpendicular to the sun; 0: the sun is in the video
  float sun_radius_deg = 0.5f;           // of the disk the sun is drawn as
};

// Flow attenuation around the sun: no warp within `inner_deg` of the sun, full warp
// beyond `outer_deg` (the talk: the sun does not move with the clouds).
struct FlowAttenuation {
  float inner_deg = 4.0f;
  float outer_deg = 12.0f;
};

// The divisor of range reduction at unit direction d: SH radiance, at least floor.
inline vec3 reduction_divisor(const shlight::ShCartesian& sh, float floor, const vec3& d) {
  return glm::max(shlight::sh_evaluate(sh, d), vec3(floor));
}

// Log-scale encoding of a ratio (> 0) into [0, 1], clamped; and its inverse.
inline float encode_ratio(float ratio, float log_lo, float log_hi) {
  const float l = std::log2(std::max(ratio, 1e-30f));
  return std::clamp((l - log_lo) / (log_hi - log_lo), 0.0f, 1.0f);
}
inline float decode_ratio(float q, float log_lo, float log_hi) { return std::exp2(log_lo + q * (log_hi - log_lo)); }

// The direction a paraboloid texture coordinate looks at; coordinates outside the
// circle are pulled onto it (the horizon), as the stored map extends the horizon.
inline vec3 paraboloid_uv_direction(const vec2& uv) {
  vec2 st = 2.0f * uv - 1.0f;
  const float r2 = glm::dot(st, st);
  if (r2 > 1.0f) st /= std::sqrt(r2);
  return shlight::detail::paraboloid_direction(st.x, st.y);
}

// 1 far from the sun, 0 near it, smooth in between.
inline float flow_attenuation(const vec3& d, const vec3& sun, const FlowAttenuation& a) {
  const float angle = std::acos(std::clamp(glm::dot(d, sun), -1.0f, 1.0f)) * (180.0f / kPi);
  const float x = std::clamp((angle - a.inner_deg) / (a.outer_deg - a.inner_deg), 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

// Bilinear sample of a grid x grid flow field (row-major, row 0 at v = 0) at uv,
// with GL's convention for a grid x grid RG16F texture with GL_LINEAR and
// GL_CLAMP_TO_EDGE: texel centres at (i + 0.5) / grid.
inline vec2 sample_flow(std::span<const vec2> flow, int grid, const vec2& uv) {
  const vec2 p = glm::clamp(uv * float(grid) - 0.5f, vec2(0.0f), vec2(float(grid - 1)));
  const int x0 = std::min(int(p.x), grid - 1), y0 = std::min(int(p.y), grid - 1);
  const int x1 = std::min(x0 + 1, grid - 1), y1 = std::min(y0 + 1, grid - 1);
  const vec2 f = p - vec2(x0, y0);
  const vec2 a = glm::mix(flow[y0 * grid + x0], flow[y0 * grid + x1], f.x);
  const vec2 b = glm::mix(flow[y1 * grid + x0], flow[y1 * grid + x1], f.x);
  return glm::mix(a, b, f.y);
}

// Bilinear sample of an 8-bit RGB(A) image at uv as q in [0, 1] (GL_LINEAR,
// GL_CLAMP_TO_EDGE on a UNORM8 texture). `pixels` rows top to bottom (v = 0 first).
inline vec3 sample_q(const std::uint8_t* pixels, int width, int height, int channels, const vec2& uv) {
  const float px = std::clamp(uv.x * float(width) - 0.5f, 0.0f, float(width - 1));
  const float py = std::clamp(uv.y * float(height) - 0.5f, 0.0f, float(height - 1));
  const int x0 = std::min(int(px), width - 1), y0 = std::min(int(py), height - 1);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const float fx = px - float(x0), fy = py - float(y0);
  auto texel = [&](int x, int y) {
    const std::uint8_t* p = pixels + (std::size_t(y) * width + x) * channels;
    return vec3(p[0], p[1], p[2]) * (1.0f / 255.0f);
  };
  return glm::mix(glm::mix(texel(x0, y0), texel(x1, y0), fx), glm::mix(texel(x0, y1), texel(x1, y1), fx), fy);
}

// HDR radiance from an encoded sample q taken at texture coordinate uv of a frame.
inline vec3 restore_hdr(const vec3& q, const vec2& uv, const shlight::ShCartesian& sh, float floor, float log_lo,
                        float log_hi) {
  const vec3 ratio(decode_ratio(q.x, log_lo, log_hi), decode_ratio(q.y, log_lo, log_hi),
                   decode_ratio(q.z, log_lo, log_hi));
  return ratio * reduction_divisor(sh, floor, paraboloid_uv_direction(uv));
}

// The sun disk's radiance (RGB) of one frame: irradiance over the disk's solid angle.
inline vec3 sun_disk_radiance(const vec3& irradiance, float radius_deg) {
  const float solid_angle = 2.0f * kPi * (1.0f - std::cos(radius_deg * (kPi / 180.0f)));
  return irradiance / solid_angle;
}
// The sun's contribution in unit direction d: `radiance` inside the disk, 0 outside.
inline vec3 sun_term(const vec3& d, const vec3& sun_direction, const vec3& radiance, float cos_radius) {
  return glm::dot(d, sun_direction) >= cos_radius ? radiance : vec3(0.0f);
}

// The two texture coordinates of the warp at time t in [0, 1] between frames i and
// i+1, for the (attenuated) flow f at uv.
struct WarpCoordinates {
  vec2 current;  // into frame i
  vec2 next;     // into frame i+1
};
inline WarpCoordinates warp_coordinates(const vec2& uv, const vec2& f, float t) {
  return {uv - t * f, uv + (1.0f - t) * f};
}

// One frame's pixels and parameters, as the reference interpolation reads them.
struct FrameView {
  const std::uint8_t* pixels = nullptr;  // width x height x channels, q * 255
  int width = 0, height = 0, channels = 3;
  const shlight::ShCartesian* sh = nullptr;
  float floor = 1e-3f, log_lo = -4.0f, log_hi = 4.0f;
  vec3 sun_direction{0.0f, 1.0f, 0.0f};
  vec3 sun_radiance{0.0f};  // sun_disk_radiance(irradiance, radius)
  float sun_cos_radius = 1.0f;
};

// The interpolated HDR radiance at uv, time t in [0, 1] between `a` (frame i) and
// `b` (frame i+1), with flow field `flow` of frame i (empty: plain lerp, no warp).
inline vec3 interpolate_sky(const FrameView& a, const FrameView& b, std::span<const vec2> flow, int grid,
                            const vec3& sun, const FlowAttenuation& attenuation, const vec2& uv, float t) {
  vec2 f(0.0f);
  if (!flow.empty()) f = sample_flow(flow, grid, uv) * flow_attenuation(paraboloid_uv_direction(uv), sun, attenuation);
  const WarpCoordinates w = warp_coordinates(uv, f, t);
  const vec3 la = restore_hdr(sample_q(a.pixels, a.width, a.height, a.channels, w.current), w.current, *a.sh, a.floor,
                              a.log_lo, a.log_hi);
  const vec3 lb = restore_hdr(sample_q(b.pixels, b.width, b.height, b.channels, w.next), w.next, *b.sh, b.floor,
                              b.log_lo, b.log_hi);
  const vec3 d = paraboloid_uv_direction(uv);
  return glm::mix(la + sun_term(d, a.sun_direction, a.sun_radiance, a.sun_cos_radius),
                  lb + sun_term(d, b.sun_direction, b.sun_radiance, b.sun_cos_radius), t);
}

// Half-float storage of flow (the talk's R16G16 volume).
inline std::uint32_t pack_flow(const vec2& f) { return glm::packHalf2x16(f); }
inline vec2 unpack_flow(std::uint32_t bits) { return glm::unpackHalf2x16(bits); }

}  // namespace ictinus::videosky
