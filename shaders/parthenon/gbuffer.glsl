// The demo's G-buffer pass, after pb_geometry/geomorph.vert (progressive buffers and
// the brute-force baseline) and cbh/coarse.vert (the coarse buffer hierarchy): the
// albedo, the normal, and the geomorphed bent normal and ambient occlusion (shlight's
// bake, a vertex stream); the albedo's alpha marks the statues (their lighting is
// cross-faded). Three entry files:
//   gbuffer.frag           the procedural marble and rock (parthenon/marble.glsl) and
//                          the geomorphed vertex normal;
//   gbuffer_textured.frag  (PARTHENON_TEXTURED) the baked albedo and normal map at
//                          the pixel's texture LOD (streaming/buffer_texture.glsl): the
//                          bound textures' level 0 is the drawn buffer's LOD (the
//                          streamer's texture pages, pb_texture's renderer at LOD 0,
//                          the CBH atlas), blended towards level 1 by the geomorph weight;
//   gbuffer_resolve.frag   (PARTHENON_VISIBILITY) the same from a visibility buffer
//                          (pipeline/visibility.glsl), one full-screen pass: textured
//                          where the pixel's buffer is, else the marble.
// Or the LOD colours, either way.
#include "parthenon/parthenon_interface.h"
#include "pb_geometry/pb_interface.h"
#include "pb_geometry/lod.glsl"
// Outside the conditions: the SDK's #include expands a file once, wherever it comes first.
#include "pb_texture/pbt_interface.h"
#include "pb_texture/texture_lod.glsl"
#ifdef PARTHENON_VISIBILITY
#include "pipeline/visibility.glsl"
#endif
#ifdef PARTHENON_TEXTURED
#include "streaming/buffer_texture.glsl"
#else
#include "parthenon/marble.glsl"
#endif

#ifndef PARTHENON_VISIBILITY
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;
layout(location = PB_OUT_AMBIENT) in vec4 v_ambient;
#endif

#ifdef PARTHENON_VISIBILITY
#define u_lod_count u_vis_lod_count  // visibility.glsl's
#else
layout(location = PB_UNIFORM_LOD_COUNT) uniform int u_lod_count;
#endif
layout(location = PB_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(location = PARTHENON_UNIFORM_MATERIAL) uniform int u_material;
#if defined(PARTHENON_TEXTURED) || defined(PARTHENON_VISIBILITY)
layout(location = PBT_UNIFORM_NORMAL_MAP) uniform int u_use_normal_map;
#endif
#ifdef PARTHENON_TEXTURED
layout(binding = PBT_SAMPLER_ALBEDO) uniform PBT_TEXTURE u_albedo;  // sRGB texture: reads linear
layout(binding = PBT_SAMPLER_NORMAL) uniform PBT_TEXTURE u_normal_map;
layout(location = PBT_UNIFORM_BLEND) uniform int u_blend;
#endif

layout(location = PARTHENON_OUT_ALBEDO) out vec4 out_albedo;
layout(location = PARTHENON_OUT_NORMAL) out vec4 out_normal;
layout(location = PARTHENON_OUT_BENT) out vec4 out_bent;

void main() {
#ifdef PARTHENON_VISIBILITY
  VisSurface surface;
  if (!vis_surface(surface)) discard;
  const vec3 v_position = surface.position, v_normal = surface.normal;
  const float v_continuous_lod = surface.continuous_lod;
  const vec4 v_ambient = surface.ambient;
#endif
  vec3 n = normalize(v_normal);
#ifdef PARTHENON_VISIBILITY
  if (surface.textured && u_use_normal_map != 0) n = normalize(surface.normal_map.xyz * 2.0 - 1.0);
  vec3 albedo = surface.textured ? surface.albedo.xyz : parthenon_albedo(v_position);
#elif defined(PARTHENON_TEXTURED)
  if (u_use_normal_map != 0)
    n = normalize(pbt_buffer_fetch(u_normal_map, v_uv, v_continuous_lod, u_blend).xyz * 2.0 - 1.0);
  vec3 albedo = pbt_buffer_fetch(u_albedo, v_uv, v_continuous_lod, u_blend).xyz;
#else
  vec3 albedo = parthenon_albedo(v_position);
#endif
  // No ambient stream reads (0, 0, 0, 1): the bent normal is the normal, AO 1.
  vec3 bent = dot(v_ambient.xyz, v_ambient.xyz) > 1e-8 ? normalize(v_ambient.xyz) : n;
  if (u_view_mode == PB_MODE_LOD) albedo = pb_lod_color(v_continuous_lod, u_lod_count);
  out_albedo = vec4(albedo, u_material == PARTHENON_MATERIAL_STATUE ? 0.0 : 1.0);
  out_normal = vec4(n * 0.5 + 0.5, 1.0);
  out_bent = vec4(bent * 0.5 + 0.5, clamp(v_ambient.w, 0.0, 1.0));
}
