// The per-texel math of video-sky playback. Mirrors include/ictinus/videosky/
// playback.hpp function by function, in the same order (the GL test compares the
// two): bilinear samples of the encoded q, log decode, times max(SH, floor), the
// sun disk at the output direction, the flow warp attenuated near the sun.
#ifndef ICTINUS_VIDEOSKY_GLSL
#define ICTINUS_VIDEOSKY_GLSL

#include "shlight/sh.glsl"
#include "videosky/videosky_interface.h"

struct VideoskyFrame {
  ShCartesian sh;
  vec4 reduction;      // floor, log_lo, log_hi, texture layer
  vec4 sun_direction;  // xyz unit, w = cos(disk radius)
  vec4 sun_radiance;   // rgb
};

layout(std140, binding = VIDEOSKY_BLOCK) uniform VideoskyBlock {
  VideoskyFrame u_frame[2];  // frame i, frame i + 1
  vec4 u_interp;             // t, flow layer, use flow (0/1), exposure
  vec4 u_attenuation;        // inner deg, outer deg, debug view, sun direction for attenuation: unused
  vec4 u_attenuation_sun;    // xyz: the sun the flow is attenuated around
};

layout(binding = VIDEOSKY_TEXTURE_FRAMES) uniform sampler2DArray u_frames;
layout(binding = VIDEOSKY_TEXTURE_FLOW) uniform sampler2DArray u_flow;

vec3 videosky_paraboloid_direction(vec2 uv) {
  vec2 st = 2.0 * uv - 1.0;
  float r2 = dot(st, st);
  if (r2 > 1.0) st /= sqrt(r2);
  float q = dot(st, st);
  return vec3(2.0 * st.x, 1.0 - q, 2.0 * st.y) / (1.0 + q);
}

vec2 videosky_paraboloid_uv(vec3 d) {
  float k = 1.0 / (1.0 + d.y);
  return 0.5 * (d.xz * k + 1.0);
}

float videosky_flow_attenuation(vec3 d, vec3 sun, float inner_deg, float outer_deg) {
  float angle = degrees(acos(clamp(dot(d, sun), -1.0, 1.0)));
  float x = clamp((angle - inner_deg) / (outer_deg - inner_deg), 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

vec3 videosky_restore(vec3 q, vec2 uv, VideoskyFrame f) {
  vec3 ratio = exp2(f.reduction.y + q * (f.reduction.z - f.reduction.y));
  return ratio * max(sh_evaluate(f.sh, videosky_paraboloid_direction(uv)), vec3(f.reduction.x));
}

vec3 videosky_sun(vec3 d, VideoskyFrame f) {
  return dot(d, f.sun_direction.xyz) >= f.sun_direction.w ? f.sun_radiance.xyz : vec3(0.0);
}

vec2 videosky_flow_at(vec2 uv) {
  if (u_interp.z < 0.5) return vec2(0.0);
  vec2 f = texture(u_flow, vec3(uv, u_interp.y)).xy;
  return f * videosky_flow_attenuation(videosky_paraboloid_direction(uv), u_attenuation_sun.xyz, u_attenuation.x,
                                       u_attenuation.y);
}

// The interpolated HDR radiance at paraboloid coordinate uv.
vec3 videosky_interpolate(vec2 uv) {
  float t = u_interp.x;
  vec2 f = videosky_flow_at(uv);
  vec2 uv_a = uv - t * f, uv_b = uv + (1.0 - t) * f;
  vec3 qa = texture(u_frames, vec3(uv_a, u_frame[0].reduction.w)).xyz;
  vec3 qb = texture(u_frames, vec3(uv_b, u_frame[1].reduction.w)).xyz;
  vec3 d = videosky_paraboloid_direction(uv);
  vec3 la = videosky_restore(qa, uv_a, u_frame[0]) + videosky_sun(d, u_frame[0]);
  vec3 lb = videosky_restore(qb, uv_b, u_frame[1]) + videosky_sun(d, u_frame[1]);
  return mix(la, lb, t);
}

// What the debug views show at uv (LDR, display-ready), or the HDR radiance.
vec3 videosky_view(vec2 uv) {
  int view = int(u_attenuation.z + 0.5);
  if (view == VIDEOSKY_VIEW_FLOW) return vec3(0.5 + 8.0 * videosky_flow_at(uv), 0.5);
  if (view == VIDEOSKY_VIEW_REDUCED) return texture(u_frames, vec3(uv, u_frame[0].reduction.w)).xyz;
  return videosky_interpolate(uv);
}

#endif
