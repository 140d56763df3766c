#version 450 core
// The sample's lighting: albedo * (ambient + sun * N.L * shadow), or the shadow
// factor alone as grey (--debug-view shadow; lit is white).
#include "shadows/shadows_interface.h"
#include "common/lighting.glsl"

layout(location = 0) in vec2 v_uv;

layout(binding = SHADOWS_UNIT_DEPTH) uniform sampler2D u_depth;
layout(binding = SHADOWS_UNIT_NORMAL) uniform sampler2D u_normal;
layout(binding = SHADOWS_UNIT_ALBEDO) uniform sampler2D u_albedo;
layout(binding = SHADOWS_UNIT_SHADOW) uniform sampler2D u_shadow;

layout(location = SHADOWS_UNIFORM_COMPOSITE_TO_SUN) uniform vec3 u_to_sun;
layout(location = SHADOWS_UNIFORM_COMPOSITE_MODE) uniform int u_mode;

layout(location = 0) out vec4 out_color;

const vec3 kBackground = vec3(0.07, 0.08, 0.10);  // samples::kBackground

void main() {
  const ivec2 pixel = ivec2(gl_FragCoord.xy);
  const float shadow = texelFetch(u_shadow, pixel, 0).x;
  if (u_mode == 1) {
    out_color = vec4(vec3(shadow), 1.0);
    return;
  }
  if (texelFetch(u_depth, pixel, 0).x >= 1.0) {
    out_color = vec4(kBackground, 1.0);
    return;
  }
  const vec3 n = normalize(texelFetch(u_normal, pixel, 0).xyz * 2.0 - 1.0);
  const vec3 albedo = texelFetch(u_albedo, pixel, 0).xyz;
  const vec3 lit = albedo * (kAmbient + (1.0 - kAmbient) * max(dot(n, u_to_sun), 0.0) * shadow);
  out_color = vec4(linear_to_srgb(lit), 1.0);
}
