#version 450 core
// Textured progressive buffers: albedo, object-space normal map and (where
// baked) half-resolution ambient occlusion of the cluster's texture at LOD + t
// (texture_lod.glsl), or a debug view. AO scales the ambient term.
#include "pb_geometry/pb_interface.h"
#include "pb_texture/pbt_interface.h"
#include "pb_texture/texture_lod.glsl"
#include "common/lighting.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;

layout(binding = PBT_SAMPLER_ALBEDO) uniform sampler2D u_albedo;  // sRGB texture: reads linear
layout(binding = PBT_SAMPLER_NORMAL) uniform sampler2D u_normal_map;
layout(binding = PBT_SAMPLER_OCCLUSION) uniform sampler2D u_occlusion;  // .x = AO, same chart UVs

layout(location = PB_UNIFORM_LOD) uniform int u_lod;
layout(location = PB_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;
layout(location = PBT_UNIFORM_BLEND) uniform int u_blend;
layout(location = PBT_UNIFORM_VIEW) uniform int u_view;
layout(location = PBT_UNIFORM_NORMAL_MAP) uniform int u_use_normal_map;
layout(location = PBT_UNIFORM_CHART_COLOR) uniform vec3 u_chart_color;
layout(location = PBT_UNIFORM_STRETCH) uniform float u_stretch;
layout(location = PBT_UNIFORM_TEXTURE_SIZE) uniform float u_texture_size;
layout(location = PBT_UNIFORM_OCCLUSION) uniform int u_use_occlusion;

layout(location = 0) out vec4 out_color;

// Blue (low) -> green -> red (high), x in [0, 1].
vec3 heat(float x) {
  x = clamp(x, 0.0, 1.0);
  return x < 0.5 ? mix(vec3(0.1, 0.2, 1.0), vec3(0.1, 0.9, 0.2), 2.0 * x) : mix(vec3(0.1, 0.9, 0.2), vec3(1.0, 0.1, 0.1), 2.0 * x - 1.0);
}

void main() {
  vec3 n = v_normal;
  if (u_use_normal_map != 0) n = pbt_fetch(u_normal_map, v_uv, v_continuous_lod, u_lod, u_blend).xyz * 2.0 - 1.0;
  vec3 albedo;
  if (u_view == PBT_VIEW_ALBEDO) {
    out_color = vec4(pbt_fetch(u_albedo, v_uv, v_continuous_lod, u_lod, u_blend).xyz, 1.0);
    return;
  }
  float ao = u_use_occlusion != 0 ? pbt_fetch(u_occlusion, v_uv, v_continuous_lod, u_lod, u_blend).x : 1.0;
  if (u_view == PBT_VIEW_OCCLUSION) {
    out_color = vec4(vec3(ao), 1.0);
    return;
  }
  if (u_view == PBT_VIEW_CHARTS) {
    albedo = u_chart_color;
  } else if (u_view == PBT_VIEW_STRETCH) {
    albedo = heat(log2(max(u_stretch, 1.0)) / 4.0);  // 1 (isometric) blue ... 16 and above red
  } else if (u_view == PBT_VIEW_TEXEL_DENSITY) {
    // Texels of the drawn level per pixel: 1 green, 1/4 blue, 4 red.
    float level_size = u_texture_size / exp2(v_continuous_lod);
    vec2 texels = vec2(length(dFdx(v_uv)), length(dFdy(v_uv))) * level_size;
    albedo = heat(0.5 + 0.25 * log2(max(max(texels.x, texels.y), 1e-6)));
  } else {
    albedo = pbt_fetch(u_albedo, v_uv, v_continuous_lod, u_lod, u_blend).xyz;
  }
  // lambert() of common/lighting.glsl with its ambient term times AO.
  float direct = max(dot(normalize(n), u_to_light), 0.0);
  out_color = vec4(linear_to_srgb(albedo * (kAmbient * ao + (1.0 - kAmbient) * direct)), 1.0);
}
