#version 450 core
// The demo's lighting pass over the G-buffer (the talk's "Ambient Lighting from Sky",
// "Direct Lighting from the Sun", "Haze & Lighting for Far Geometry"):
//   ambient = SH irradiance of the sky (sun removed) at the bent normal x AO,
//   sun     = the sun extracted from the video sky x N.L x the shadow factor x clouds,
//   haze    = toward the sky colour at the horizon (SH radiance), by distance,
//   statues = that light cross-faded with a museum's (its SH and its brightest light,
//             unshadowed), the talk's "Fading in the sculptures",
//   plain   = where no geometry was drawn below the horizon: the land around the
//             rock, a plane at its foot under the same sky light and haze (so it
//             fades into the horizon instead of showing the sky's lower half),
// exposed and tone-mapped as the video sky is (videosky/sky.frag). This pass
// discards where the sky shows and writes the G-buffer's depth elsewhere (the
// plain's just in front of the sky), so the sky, drawn after it at the far plane,
// is shaded only where it shows.
#include "parthenon/parthenon_interface.h"
#include "shlight/sh.glsl"
#include "videosky/videosky.glsl"

layout(location = 0) in vec2 v_uv;

layout(binding = PARTHENON_UNIT_DEPTH) uniform sampler2D u_depth;
layout(binding = PARTHENON_UNIT_ALBEDO) uniform sampler2D u_albedo;
layout(binding = PARTHENON_UNIT_NORMAL) uniform sampler2D u_normal;
layout(binding = PARTHENON_UNIT_BENT) uniform sampler2D u_bent;
layout(binding = PARTHENON_UNIT_SHADOW) uniform sampler2D u_shadow;

layout(std140, binding = PARTHENON_BLOCK_LIGHTING) uniform CompositeUniforms { CompositeBlock u_composite; };

layout(location = PARTHENON_UNIFORM_INVERSE_VIEW_PROJECTION) uniform mat4 u_inverse_view_projection;
layout(location = PARTHENON_UNIFORM_EYE) uniform vec3 u_eye;
layout(location = PARTHENON_UNIFORM_MODE) uniform int u_mode;

layout(location = 0) out vec4 out_color;

const float kPi = 3.14159265358979;
const float kInFrontOfTheSky = 0.99999;  // nearer than the far plane in a 24-bit depth buffer

vec3 display(vec3 radiance) {
  vec3 c = radiance * u_composite.switches.x;
  c = c / (1.0 + c);  // Reinhard, as the sky
  return pow(c, vec3(1.0 / 2.2));
}

// Cloud cover where the sun ray from p crosses the cloud layer, read from the video
// sky as seen from the scene's centre: clouds are grey-white, clear sky is blue.
float cloud_shadow(vec3 p, vec3 to_sun) {
  if (u_composite.switches.w < 0.5 || u_composite.haze.z <= 0.0 || to_sun.y < 0.02) return 1.0;
  vec3 q = p + to_sun * ((u_composite.haze.z - p.y) / to_sun.y);
  vec3 look = normalize(q);
  vec3 c = videosky_interpolate(videosky_paraboloid_uv(look));
  float whiteness = min(c.x, min(c.y, c.z)) / max(max(c.x, max(c.y, c.z)), 1e-6);
  float glare = smoothstep(0.990, 0.9945, dot(look, to_sun));  // the sun's own halo is not cloud
  return 1.0 - u_composite.haze.w * smoothstep(0.55, 0.9, whiteness) * (1.0 - glare);
}

// The horizontal direction of `view`.
vec3 horizontal(vec3 view) {
  const vec3 h = vec3(view.x, 0.0, view.z);
  return dot(h, h) > 1e-8 ? normalize(h) : vec3(0.0, 0.0, -1.0);
}

// Haze toward `horizon` (the sky's colour there) by the length of `view`.
vec3 hazed(vec3 color, vec3 view, vec3 horizon) {
  return mix(color, horizon, 1.0 - exp(-u_composite.haze.x * max(length(view) - u_composite.haze.y, 0.0)));
}

void main() {
  const ivec2 pixel = ivec2(gl_FragCoord.xy);
  const float depth = texelFetch(u_depth, pixel, 0).x;
  gl_FragDepth = min(depth, kInFrontOfTheSky);
  if (depth >= 1.0) {
    // No geometry: the sky (drawn after) above the horizon, the plain below it.
    const vec4 far = u_inverse_view_projection * vec4(v_uv * 2.0 - 1.0, 1.0, 1.0);
    const vec3 d = normalize(far.xyz / far.w - u_eye);
    const float t = (u_composite.plain.w - u_eye.y) / d.y;
    if (d.y >= 0.0 || !(t > 0.0) || u_mode != PARTHENON_MODE_LIT) discard;
    const vec3 q = u_eye + t * d, up = vec3(0.0, 1.0, 0.0);
    vec3 irradiance = max(sh_evaluate(u_composite.irradiance, up), 0.0);
    irradiance += u_composite.sun_irradiance.xyz * max(u_composite.to_sun.y, 0.0) * cloud_shadow(q, u_composite.to_sun.xyz);
    const vec3 horizon = max(sh_evaluate(u_composite.radiance, horizontal(d)), 0.0);
    out_color = vec4(display(hazed(u_composite.plain.xyz * irradiance / kPi, q - u_eye, horizon)), 1.0);
    return;
  }
  const vec4 clip = u_inverse_view_projection * vec4(v_uv * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
  const vec3 p = clip.xyz / clip.w;
  const vec4 albedo_material = texelFetch(u_albedo, pixel, 0);
  const vec3 albedo = albedo_material.xyz;
  const bool statue = albedo_material.w < 0.5;
  const vec3 n = normalize(texelFetch(u_normal, pixel, 0).xyz * 2.0 - 1.0);
  const vec4 bent_ao = texelFetch(u_bent, pixel, 0);
  // Ambient occlusion off: the plain normal, unoccluded.
  const bool occlusion = u_composite.switches.y > 0.5;
  const vec3 bent = occlusion ? normalize(bent_ao.xyz * 2.0 - 1.0) : n;
  const float ao = occlusion ? bent_ao.w : 1.0;
  const float shadow = u_composite.switches.z > 0.5 ? texelFetch(u_shadow, pixel, 0).x : 1.0;
  if (u_mode == PARTHENON_MODE_ALBEDO) {
    out_color = vec4(pow(albedo, vec3(1.0 / 2.2)), 1.0);
    return;
  }
  if (u_mode == PARTHENON_MODE_AO) {
    out_color = vec4(vec3(bent_ao.w), 1.0);
    return;
  }
  if (u_mode == PARTHENON_MODE_SHADOW) {
    out_color = vec4(vec3(shadow), 1.0);
    return;
  }
  const vec3 to_sun = u_composite.to_sun.xyz;
  vec3 irradiance = max(sh_evaluate(u_composite.irradiance, bent), 0.0) * ao;
  irradiance += u_composite.sun_irradiance.xyz * max(dot(n, to_sun), 0.0) * shadow * cloud_shadow(p, to_sun);
  if (statue) {
    vec3 museum = max(sh_evaluate(u_composite.museum_irradiance, bent), 0.0) * ao;
    museum += u_composite.museum_light.xyz * max(dot(n, u_composite.museum_to_light.xyz), 0.0);
    irradiance = mix(museum, irradiance, u_composite.statues.x);
  }
  const vec3 view = p - u_eye;
  out_color = vec4(display(hazed(albedo * irradiance / kPi, view, max(sh_evaluate(u_composite.radiance, horizontal(view)), 0.0))), 1.0);
}
