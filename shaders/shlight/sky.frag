#version 450 core
// shlight: the latlong skies of both conditions, mixed by the fade weight, blended
// toward the SH haze colour near the horizon ("sky blended using horizon").
#include "shlight_interface.h"
#include "lighting.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = SHL_UNIFORM_INV_VIEW_PROJECTION) uniform mat4 u_inv_view_projection;
layout(location = SHL_UNIFORM_EYE) uniform vec3 u_eye;
layout(binding = SHL_TEXTURE_SKY) uniform sampler2D u_sky;
layout(binding = SHL_TEXTURE_SKY_B) uniform sampler2D u_sky_b;

layout(location = 0) out vec4 out_color;

void main() {
  vec4 far = u_inv_view_projection * vec4(v_ndc, 1.0, 1.0);
  vec3 d = normalize(far.xyz / far.w - u_eye);
  vec2 uv = shlight_latlong_uv(d);
  // Explicit LOD: the longitude seam would otherwise pick a tiny mip (there is one level anyway).
  vec3 sky = mix(textureLod(u_sky, uv, 0.0).xyz, textureLod(u_sky_b, uv, 0.0).xyz, u_lighting.haze.w);
  if (u_lighting.haze.z > 0.0) sky = mix(sky, shlight_haze_color(d), (1.0 - smoothstep(0.0, u_lighting.haze.z, abs(d.y))) * 0.8);
  out_color = vec4(shlight_display(sky), 1.0);
}
