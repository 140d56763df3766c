#version 450 core
#ifdef PB_VISIBILITY
#extension GL_ARB_shader_draw_parameters : require
#endif
// Progressive-buffer geomorph (Sander & Mitchell 2005, "Buffer geomorphing"):
// each vertex blends its fine attributes with its parent's in the next coarser
// LOD by a weight from its own distance to the eye.
#include "pb_interface.h"
#include "lod.glsl"

layout(location = PB_ATTRIB_FINE_POSITION_U) in vec4 in_fine_position_u;
layout(location = PB_ATTRIB_FINE_NORMAL_V) in vec4 in_fine_normal_v;
layout(location = PB_ATTRIB_COARSE_POSITION_U) in vec4 in_coarse_position_u;
layout(location = PB_ATTRIB_COARSE_NORMAL_V) in vec4 in_coarse_normal_v;
// Disabled attributes read (0, 0, 0, 1): no bent normal, no occlusion.
layout(location = PB_ATTRIB_FINE_AMBIENT) in vec4 in_fine_ambient;
layout(location = PB_ATTRIB_COARSE_AMBIENT) in vec4 in_coarse_ambient;

layout(location = PB_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = PB_UNIFORM_EYE) uniform vec3 u_eye;
#ifdef PB_BATCHED
// Many buffers in one multi-draw (streaming's GlStreamer): each draw's LOD (and its
// texture's layer) comes by its base instance (PB_DRAW_ID) from an instanced
// attribute, its morph from per-LOD arrays.
layout(location = PB_ATTRIB_DRAW_LOD) in float in_draw;
layout(location = PB_UNIFORM_MORPH_STARTS) uniform float u_morph_starts[PB_MAX_LODS];
layout(location = PB_UNIFORM_INV_ZONES) uniform float u_inv_zones[PB_MAX_LODS];
#else
layout(location = PB_UNIFORM_MORPH_START) uniform float u_morph_start;
layout(location = PB_UNIFORM_INV_ZONE) uniform float u_inv_zone;
layout(location = PB_UNIFORM_LOD) uniform int u_lod;
#endif

// Captured by transform feedback in the CPU/GPU agreement test.
layout(xfb_buffer = 0, xfb_offset = 0, location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out float v_continuous_lod;
layout(xfb_buffer = 0, xfb_offset = 16, location = PB_OUT_AMBIENT) out vec4 v_ambient;
#ifdef PB_BATCHED
layout(location = PB_OUT_DRAW) flat out ivec2 v_draw;  // LOD, texture layer
#endif
#ifdef PB_VISIBILITY
// A visibility buffer's geometry pass (pipeline/visibility.frag): each command of a
// multi-draw is a record of its own.
layout(location = PB_UNIFORM_FIRST_RECORD) uniform uint u_first_record;
layout(location = PB_OUT_RECORD) flat out uint v_record;
#endif

void main() {
#ifdef PB_BATCHED
  const int draw = int(in_draw);
  const int u_lod = draw % PB_MAX_LODS;
  v_draw = ivec2(u_lod, draw / PB_MAX_LODS);
  const float u_morph_start = u_morph_starts[u_lod], u_inv_zone = u_inv_zones[u_lod];
#endif
  // The same float expression as LodBands::morph_weight on the CPU.
  float t = pb_morph_weight(u_morph_start, u_inv_zone, length(u_eye - in_fine_position_u.xyz));
  vec4 position_u = pb_morph(in_fine_position_u, in_coarse_position_u, t);
  vec4 normal_v = pb_morph(in_fine_normal_v, in_coarse_normal_v, t);
  v_position = position_u.xyz;
  v_normal = normal_v.xyz;
  v_uv = vec2(position_u.w, normal_v.w);
  v_continuous_lod = float(u_lod) + t;
  v_ambient = pb_morph(in_fine_ambient, in_coarse_ambient, t);
  gl_Position = u_view_projection * vec4(position_u.xyz, 1.0);
#ifdef PB_VISIBILITY
  v_record = u_first_record + uint(gl_DrawIDARB);
#endif
}
