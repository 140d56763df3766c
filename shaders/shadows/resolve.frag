#version 450 core
// The shadow resolve: per pixel of the camera's depth buffer, the shadow factor
// from the sun's map by rotated Poisson PCF, and with the reprojection cache on,
// blended into the reprojected history (Nehab et al. 2007; the talk's "Reusing
// shadow map tests": read the previous result with the previous frame's
// projection, combine recursively, store the new value).
#include "shadows/shadows_interface.h"
#include "shadows/pcf.glsl"
#include "shadows/reprojection.glsl"

layout(location = 0) in vec2 v_uv;

layout(binding = SHADOWS_UNIT_DEPTH) uniform sampler2D u_depth;
layout(binding = SHADOWS_UNIT_NORMAL) uniform sampler2D u_normal;
layout(binding = SHADOWS_UNIT_SHADOW_MAP) uniform sampler2DShadow u_shadow_map;
layout(binding = SHADOWS_UNIT_NOISE) uniform sampler2D u_noise;
layout(binding = SHADOWS_UNIT_HISTORY) uniform sampler2D u_history;

layout(location = SHADOWS_UNIFORM_INVERSE_VIEW_PROJECTION) uniform mat4 u_inverse_view_projection;
layout(location = SHADOWS_UNIFORM_PREVIOUS_VIEW_PROJECTION) uniform mat4 u_previous_view_projection;
layout(location = SHADOWS_UNIFORM_LIGHT_VIEW_PROJECTION) uniform mat4 u_light_view_projection;
layout(location = SHADOWS_UNIFORM_LIGHT_ROTATION) uniform mat3 u_light_rotation;
layout(location = SHADOWS_UNIFORM_TAP_COUNT) uniform int u_tap_count;
layout(location = SHADOWS_UNIFORM_TAP_FIRST) uniform int u_tap_first;
layout(location = SHADOWS_UNIFORM_FILTER_RADIUS) uniform float u_filter_radius;
layout(location = SHADOWS_UNIFORM_MAP_SIZE) uniform float u_map_size;
layout(location = SHADOWS_UNIFORM_BIAS) uniform vec3 u_bias;
layout(location = SHADOWS_UNIFORM_TEXEL_TO_WINDOW) uniform float u_texel_to_window;
layout(location = SHADOWS_UNIFORM_TO_SUN) uniform vec3 u_to_sun;
layout(location = SHADOWS_UNIFORM_AMORTIZED) uniform int u_amortized;
layout(location = SHADOWS_UNIFORM_MAX_HISTORY) uniform float u_max_history;
layout(location = SHADOWS_UNIFORM_DEPTH_TOLERANCE) uniform float u_depth_tolerance;
layout(location = SHADOWS_UNIFORM_VIEW_PROJECTION_ROW3) uniform vec4 u_view_projection_row3;
layout(location = SHADOWS_UNIFORM_TAPS) uniform vec2 u_taps[SHADOWS_MAX_TAPS];

layout(location = SHADOWS_OUTPUT_HISTORY) out vec4 out_history;  // (view depth, count, 0, shadow)
layout(location = SHADOWS_OUTPUT_FINAL) out float out_final;

void write(float view_depth, float count, float shadow) {
  out_history = vec4(view_depth, count, 0.0, shadow);
  out_final = shadow;
}

void main() {
  const ivec2 pixel = ivec2(gl_FragCoord.xy);
  const ivec2 size = textureSize(u_depth, 0);
  const float depth = texelFetch(u_depth, pixel, 0).x;
  if (depth >= 1.0) {  // background: lit, and no history for anyone to reuse
    write(0.0, 0.0, 1.0);
    return;
  }
  const vec2 uv = (vec2(pixel) + 0.5) / vec2(size);
  const vec3 world = world_from_depth(u_inverse_view_projection, uv, depth);
  const float view_depth = dot(u_view_projection_row3, vec4(world, 1.0));
  const vec3 normal = normalize(texelFetch(u_normal, pixel, 0).xyz * 2.0 - 1.0);

  float shadow = 0.0;  // facing away from the sun: in its own shadow
  if (dot(normal, u_to_sun) > 0.0) {
    const vec4 light_clip = u_light_view_projection * vec4(world, 1.0);
    const vec3 map = light_clip.xyz * 0.5 + 0.5;  // orthographic: w = 1
    if (any(lessThan(map, vec3(0.0))) || any(greaterThan(map, vec3(1.0)))) {
      shadow = 1.0;  // outside the map: nothing casts there
    } else {
      const ReceiverPlane plane = receiver_plane(u_bias, u_light_rotation * normal, u_texel_to_window);
      const vec2 rotation = texelFetch(u_noise, pixel % textureSize(u_noise, 0), 0).xy;
      shadow = pcf(u_shadow_map, map.xy, map.z, plane, u_taps, u_tap_first, u_tap_count, u_filter_radius, rotation,
                   u_map_size);
    }
  }

  if (u_amortized == 0) {
    write(view_depth, 1.0, shadow);
    return;
  }
  // Reuse: the history pixel where this point was last frame, if it was this point.
  vec2 entry = vec2(shadow, 0.0);
  const Reprojected previous = reproject(u_previous_view_projection, world);
  if (previous.on_screen) {
    const vec4 stored = texelFetch(u_history, history_pixel(previous.uv, size), 0);
    if (history_matches(stored.x, previous.view_depth, u_depth_tolerance)) entry = vec2(stored.w, stored.y);
  }
  const vec2 blended = blend_history(entry, shadow, u_max_history);
  write(view_depth, blended.y, blended.x);
}
