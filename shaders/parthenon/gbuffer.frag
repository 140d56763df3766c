#version 450 core
// The demo's G-buffer pass, after pb_geometry/geomorph.vert (progressive buffers and
// the brute-force baseline) and cbh/coarse.vert (the coarse buffer hierarchy): albedo
// from the procedural marble and rock (or the LOD colours), the geomorphed normal and
// the geomorphed bent normal and ambient occlusion (shlight's bake, a vertex stream);
// the albedo's alpha marks the statues (their lighting is cross-faded).
#include "parthenon/parthenon_interface.h"
#include "pb_geometry/pb_interface.h"
#include "pb_geometry/lod.glsl"
#include "parthenon/marble.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;
layout(location = PB_OUT_AMBIENT) in vec4 v_ambient;

layout(location = PB_UNIFORM_LOD_COUNT) uniform int u_lod_count;
layout(location = PB_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(location = PARTHENON_UNIFORM_MATERIAL) uniform int u_material;

layout(location = PARTHENON_OUT_ALBEDO) out vec4 out_albedo;
layout(location = PARTHENON_OUT_NORMAL) out vec4 out_normal;
layout(location = PARTHENON_OUT_BENT) out vec4 out_bent;

void main() {
  vec3 n = normalize(v_normal);
  // No ambient stream reads (0, 0, 0, 1): the bent normal is the normal, AO 1.
  vec3 bent = dot(v_ambient.xyz, v_ambient.xyz) > 1e-8 ? normalize(v_ambient.xyz) : n;
  vec3 albedo = u_view_mode == PB_MODE_LOD ? pb_lod_color(v_continuous_lod, u_lod_count) : parthenon_albedo(v_position);
  out_albedo = vec4(albedo, u_material == PARTHENON_MATERIAL_STATUE ? 0.0 : 1.0);
  out_normal = vec4(n * 0.5 + 0.5, 1.0);
  out_bent = vec4(bent * 0.5 + 0.5, clamp(v_ambient.w, 0.0, 1.0));
}
