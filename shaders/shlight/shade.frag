#version 450 core
// shlight: ambient = SH irradiance(bent normal) x AO, sun on a bump-detailed
// normal with cloud shadows on far geometry, haze by distance, and two lighting
// conditions cross-faded in one pass (see include/ictinus/shlight/gl_renderer.hpp).
#include "shlight_interface.h"
#include "lighting.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_bent_normal;
layout(location = 3) in float v_ao;

layout(location = SHL_UNIFORM_EYE) uniform vec3 u_eye;
layout(location = SHL_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(binding = SHL_TEXTURE_SKY) uniform sampler2D u_sky;
layout(binding = SHL_TEXTURE_DETAIL) uniform sampler2D u_detail_height;
layout(binding = SHL_TEXTURE_SKY_B) uniform sampler2D u_sky_b;

layout(location = 0) out vec4 out_color;

// Bump detail: the gradient of a tiling height map, projected on the three axis
// planes and blended by the normal (triplanar), tilts the normal.
vec3 detail_normal(vec3 p, vec3 n) {
  if (u_lighting.detail.y <= 0.0) return n;
  vec3 w = pow(abs(n), vec3(4.0));
  w /= w.x + w.y + w.z;
  // The finite difference spans the texel of the mip level in use, so the bump
  // averages out with distance instead of aliasing.
  vec2 texel = 1.0 / vec2(textureSize(u_detail_height, 0));
  float lod = textureQueryLod(u_detail_height, (p / u_lighting.detail.x).xz).y;
  texel *= exp2(max(lod, 0.0));
  vec3 uvw = p / u_lighting.detail.x;
  vec3 gradient = vec3(0.0);
  // Each plane gives d(height)/d(its two axes).
  vec2 planes[3] = vec2[3](uvw.yz, uvw.zx, uvw.xy);
  for (int i = 0; i < 3; ++i) {
    vec2 uv = planes[i];
    float h = texture(u_detail_height, uv).x;
    vec2 d = vec2(texture(u_detail_height, uv + vec2(texel.x, 0.0)).x - h,
                  texture(u_detail_height, uv + vec2(0.0, texel.y)).x - h) / texel;
    vec3 g = i == 0 ? vec3(0.0, d.x, d.y) : i == 1 ? vec3(d.y, 0.0, d.x) : vec3(d.x, d.y, 0.0);
    gradient += w[i] * g;
  }
  gradient -= n * dot(gradient, n);  // tangential part only
  return normalize(n - u_lighting.detail.y * gradient);  // world height = strength x scale x h(uv)
}

// Cloud cover of the sky texture where the sun ray from p crosses the cloud layer,
// seen from the scene's centre: clouds are grey-white, the clear sky blue.
float cloud_shadow(sampler2D sky, vec3 p, vec3 to_sun) {
  if (u_lighting.clouds.x <= 0.0 || to_sun.y < 0.02) return 1.0;
  vec3 q = p + to_sun * ((u_lighting.clouds.x - p.y) / to_sun.y);
  vec3 look = normalize(q);
  vec3 c = texture(sky, shlight_latlong_uv(look)).xyz;
  float whiteness = min(c.x, min(c.y, c.z)) / max(max(c.x, max(c.y, c.z)), 1e-6);
  // Near the sun the sky is white with glare, not cloud: no shadow from within ~6 degrees of it.
  float glare = smoothstep(0.990, 0.9945, dot(look, to_sun));
  float cover = smoothstep(0.55, 0.9, whiteness) * (1.0 - glare);
  float far = u_lighting.clouds.z > 0.0 ? smoothstep(u_lighting.clouds.z, 2.0 * u_lighting.clouds.z, distance(p, u_eye)) : 1.0;
  return 1.0 - u_lighting.clouds.y * cover * far;
}

vec3 shade(int k, sampler2D sky, vec3 n, vec3 bent) {
  LightingBlockCondition c = u_lighting.condition[k];
  vec3 irradiance = max(sh_evaluate(c.irradiance, bent), 0.0) * v_ao;
  vec3 to_sun = c.sun_direction.xyz;
  float cosine = max(dot(n, to_sun), 0.0) * step(0.0, dot(normalize(v_normal), to_sun));
  irradiance += c.sun_irradiance.xyz * cosine * cloud_shadow(sky, v_world, to_sun);
  return u_lighting.albedo_exposure.xyz * irradiance / kShlightPi;
}

void main() {
  vec3 n = normalize(v_normal);
  vec3 bent = normalize(v_bent_normal);
  if (u_view_mode == SHL_VIEW_AO) {
    out_color = vec4(vec3(v_ao), 1.0);
    return;
  }
  if (u_view_mode == SHL_VIEW_BENT) {
    out_color = vec4(0.5 * bent + 0.5, 1.0);
    return;
  }
  if (u_view_mode == SHL_VIEW_IRRADIANCE) {  // white, unoccluded: E(bent) / pi of the faded sky
    vec3 e = mix(sh_evaluate(u_lighting.condition[0].irradiance, bent), sh_evaluate(u_lighting.condition[1].irradiance, bent), u_lighting.haze.w);
    out_color = vec4(shlight_display(e / kShlightPi), 1.0);
    return;
  }
  vec3 detailed = detail_normal(v_world, n);
  vec3 color = mix(shade(0, u_sky, detailed, bent), shade(1, u_sky_b, detailed, bent), u_lighting.haze.w);
  vec3 view = v_world - u_eye;
  float haze = 1.0 - exp(-u_lighting.haze.x * max(length(view) - u_lighting.haze.y, 0.0));
  color = mix(color, shlight_haze_color(normalize(view)), haze);
  out_color = vec4(shlight_display(color), 1.0);
}
