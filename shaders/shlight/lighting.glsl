// The lighting uniform block of shade.frag and sky.frag (its layout,
// LightingBlock, is shlight_blocks.h's, shared with C++), and the helpers both use.
#ifndef ICTINUS_SHLIGHT_LIGHTING_GLSL
#define ICTINUS_SHLIGHT_LIGHTING_GLSL

#include "shlight_interface.h"
#include "sh.glsl"

#include "shlight_blocks.h"

layout(std140, binding = SHL_BINDING_LIGHTING) uniform ShlightLighting { LightingBlock u_lighting; };

const float kShlightPi = 3.14159265358979;

// The latlong texture coordinates of unit direction d (envmap.hpp's convention:
// top row +Y, centre column -Z, u = 0.75 at +X).
vec2 shlight_latlong_uv(vec3 d) {
  return vec2(atan(d.x, -d.z) / (2.0 * kShlightPi) + 0.5, acos(clamp(d.y, -1.0, 1.0)) / kShlightPi);
}

// Haze colour: the sky radiance at the horizon in the direction of view (both conditions, mixed).
vec3 shlight_haze_color(vec3 view_dir) {
  vec3 h = vec3(view_dir.x, 0.0, view_dir.z);
  h = dot(h, h) > 1e-8 ? normalize(h) : vec3(0.0, 0.0, -1.0);
  return max(mix(sh_evaluate(u_lighting.condition[0].radiance, h), sh_evaluate(u_lighting.condition[1].radiance, h), u_lighting.haze.w), 0.0);
}

// Linear radiance -> display: exposure, 1 - exp(-x), sRGB encoding.
vec3 shlight_display(vec3 radiance) {
  vec3 c = 1.0 - exp(-max(radiance, 0.0) * u_lighting.albedo_exposure.w);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

#endif
