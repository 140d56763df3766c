#version 450 core
// Textured progressive buffers out of core (streaming_gl, StreamerOptions::textured).
// pb_texture's texture LOD blend (texture_lod.glsl: the texture morphs with the
// geometry by the vertex geomorph weight t) on a streamed buffer's own two-level
// texture: level 0 is its LOD's texture, level 1 the next coarser LOD's (the
// coarsest LOD has level 0 only and never morphs), a layer of a texture page
// (buffer_texture.glsl). So a buffer in video memory draws on its own, whatever else
// is resident. Shading as pb_texture/textured.frag.
#include "pb_geometry/pb_interface.h"
#include "pb_geometry/lod.glsl"
#include "streaming/buffer_texture.glsl"
#include "common/lighting.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;

layout(binding = PBT_SAMPLER_ALBEDO) uniform PBT_TEXTURE u_albedo;  // sRGB texture: reads linear
layout(binding = PBT_SAMPLER_NORMAL) uniform PBT_TEXTURE u_normal_map;

layout(location = PB_UNIFORM_LOD_COUNT) uniform int u_lod_count;
layout(location = PB_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;
layout(location = PB_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(location = PBT_UNIFORM_BLEND) uniform int u_blend;
layout(location = PBT_UNIFORM_NORMAL_MAP) uniform int u_use_normal_map;

layout(location = 0) out vec4 out_color;

void main() {
  vec3 n = v_normal;
  if (u_use_normal_map != 0) n = pbt_buffer_fetch(u_normal_map, v_uv, v_continuous_lod, u_blend).xyz * 2.0 - 1.0;
  vec3 albedo = u_view_mode == PB_MODE_LOD ? pb_lod_color(v_continuous_lod, u_lod_count)
                                           : pbt_buffer_fetch(u_albedo, v_uv, v_continuous_lod, u_blend).xyz;
  out_color = vec4(linear_to_srgb(lambert(albedo, n, u_to_light)), 1.0);
}
