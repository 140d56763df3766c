#version 450 core
// variant: SHADOWS_RESOLVE_AMORTIZED
// The shadow resolve: per pixel of the camera's depth buffer, the shadow factor
// from the sun's map by rotated Poisson PCF, and with the reprojection cache on,
// this frame's subset of the 16-tap disk combined with the other three subsets'
// last results, reprojected from the previous frame (Nehab et al. 2007; the talk's
// "Reusing shadow map tests"; include/ictinus/shadows/reprojection.hpp says why four
// results and not a running mean). Two programs: SHADOWS_RESOLVE_AMORTIZED defined
// for the cache, not for the plain filter (a uniform branch would not spare llvmpipe
// the cache's code).
#include "shadows/shadows_interface.h"
#include "shadows/pcf.glsl"
#include "shadows/reprojection.glsl"

layout(location = 0) in vec2 v_uv;

layout(binding = SHADOWS_UNIT_DEPTH) uniform sampler2D u_depth;
layout(binding = SHADOWS_UNIT_NORMAL) uniform sampler2D u_normal;
layout(binding = SHADOWS_UNIT_SHADOW_MAP) uniform sampler2DShadow u_shadow_map;
layout(binding = SHADOWS_UNIT_NOISE) uniform sampler2D u_noise;
layout(binding = SHADOWS_UNIT_HISTORY) uniform sampler2D u_history;
layout(binding = SHADOWS_UNIT_SUBSETS) uniform sampler2D u_subsets;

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
layout(location = SHADOWS_UNIFORM_SUBSET) uniform int u_subset;
layout(location = SHADOWS_UNIFORM_DEPTH_TOLERANCE) uniform float u_depth_tolerance;
layout(location = SHADOWS_UNIFORM_VIEW_PROJECTION_ROW3) uniform vec4 u_view_projection_row3;
layout(location = SHADOWS_UNIFORM_NOISE_CELL) uniform float u_noise_cell;
layout(location = SHADOWS_UNIFORM_PREVIOUS_INVERSE_VIEW_PROJECTION) uniform mat4 u_previous_inverse_view_projection;
layout(location = SHADOWS_UNIFORM_PREVIOUS_EYE) uniform vec3 u_previous_eye;
layout(location = SHADOWS_UNIFORM_PREVIOUS_ROW3) uniform vec4 u_previous_row3;
layout(location = SHADOWS_UNIFORM_TAPS) uniform vec2 u_taps[SHADOWS_MAX_TAPS];

layout(location = SHADOWS_OUTPUT_HISTORY) out vec4 out_history;  // (view depth, known subsets, 0, shadow)
layout(location = SHADOWS_OUTPUT_FINAL) out float out_final;
layout(location = SHADOWS_OUTPUT_SUBSETS) out vec4 out_subsets;

void write(float view_depth, float known, float shadow, vec4 subsets) {
  out_history = vec4(view_depth, known, 0.0, shadow);
  out_final = shadow;
  out_subsets = subsets;
}

// This frame's filter result at the point: rotated Poisson PCF of this frame's taps.
float filtered(vec3 world, vec3 normal) {
  if (dot(normal, u_to_sun) <= 0.0) return 0.0;  // facing away from the sun: in its own shadow
  const vec4 light_clip = u_light_view_projection * vec4(world, 1.0);
  const vec3 map = light_clip.xyz * 0.5 + 0.5;  // orthographic: w = 1
  if (any(lessThan(map, vec3(0.0))) || any(greaterThan(map, vec3(1.0)))) return 1.0;  // nothing casts there
  const ReceiverPlane plane = receiver_plane(u_bias, u_light_rotation * normal, u_texel_to_window);
  // The rotation belongs to the surface point (its cell in light space), not to the
  // pixel: a moving camera then takes the four subsets of one rotated disk there.
  const ivec2 cell = ivec2(floor((u_light_rotation * world).xy / u_noise_cell)) & (textureSize(u_noise, 0) - 1);
  const vec2 rotation = texelFetch(u_noise, cell, 0).xy;
  return pcf(u_shadow_map, map.xy, map.z, plane, u_taps, u_tap_first, u_tap_count, u_filter_radius, rotation,
             u_map_size);
}

void main() {
  const ivec2 pixel = ivec2(gl_FragCoord.xy);
  const ivec2 size = textureSize(u_depth, 0);
  const float depth = texelFetch(u_depth, pixel, 0).x;
  if (depth >= 1.0) {  // background: lit, and no history for anyone to reuse
    write(0.0, 0.0, 1.0, vec4(kUnknownSubset));
    return;
  }
  const vec2 uv = (vec2(pixel) + 0.5) / vec2(size);
  const vec3 world = world_from_depth(u_inverse_view_projection, uv, depth);
  const float view_depth = dot(u_view_projection_row3, vec4(world, 1.0));
  const vec3 normal = normalize(texelFetch(u_normal, pixel, 0).xyz * 2.0 - 1.0);
  const float shadow = filtered(world, normal);
#ifndef SHADOWS_RESOLVE_AMORTIZED
  write(view_depth, 1.0, shadow, vec4(kUnknownSubset));
#else

  // Reuse: the history pixels around where this point was last frame, where they saw
  // its surface. No branches: llvmpipe runs both sides of one anyway.
  const Reprojected previous = reproject(u_previous_view_projection, world);
  const HistoryFootprint footprint = history_footprint(previous.uv, size);
  const vec4 stored_depth = textureGather(u_history, footprint_gather_uv(footprint, size), 0);
  const vec4 expected = plane_view_depths(u_previous_inverse_view_projection, u_previous_eye, u_previous_row3,
                                          footprint, size, world, normal);
  vec4 weights = footprint_weights(footprint) * (previous.on_screen ? 1.0 : 0.0);
  SubsetGather gathered = SubsetGather(vec4(0.0), vec4(0.0));
  for (int c = 0; c < 4; ++c) {
    const ivec2 q = footprint_pixel(footprint, int(kGatherI[c]), int(kGatherJ[c]), size);
    const float w = history_matches(stored_depth[c], expected[c], u_depth_tolerance) ? weights[c] : 0.0;
    gather_add(gathered, texelFetch(u_subsets, q, 0), w);
  }
  const vec4 old = gather_result(gathered);
  const vec4 subsets = refresh_subset(old, u_subset, shadow);
  const vec2 combined = combine_subsets(old, u_subset, shadow);
  write(view_depth, combined.y, combined.x, subsets);
#endif
}
