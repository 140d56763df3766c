#version 450 core
// The geomorph of geomorph.vert, with the parent fetched from the next LOD's fine
// vertices through a per-vertex index instead of a duplicated coarse buffer:
// 4 bytes per vertex instead of 32 ("Possible improvements" of the talk).
#include "pb_interface.h"
#include "lod.glsl"

layout(location = PB_ATTRIB_FINE_POSITION_U) in vec4 in_fine_position_u;
layout(location = PB_ATTRIB_FINE_NORMAL_V) in vec4 in_fine_normal_v;
layout(location = PB_ATTRIB_PARENT_INDEX) in uint in_parent;
layout(location = PB_ATTRIB_FINE_AMBIENT) in vec4 in_fine_ambient;

struct PbVertex {
  vec4 position_u;
  vec4 normal_v;
};
layout(std430, binding = PB_STORAGE_FINE_VERTICES) readonly buffer FineVertices { PbVertex fine_vertices[]; };
layout(std430, binding = PB_STORAGE_FINE_AMBIENT) readonly buffer FineAmbient { vec4 fine_ambient[]; };

layout(location = PB_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = PB_UNIFORM_EYE) uniform vec3 u_eye;
layout(location = PB_UNIFORM_MORPH_START) uniform float u_morph_start;
layout(location = PB_UNIFORM_INV_ZONE) uniform float u_inv_zone;
layout(location = PB_UNIFORM_LOD) uniform int u_lod;
layout(location = PB_UNIFORM_HAS_AMBIENT) uniform int u_has_ambient;

layout(xfb_buffer = 0, xfb_offset = 0, location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out float v_continuous_lod;
layout(xfb_buffer = 0, xfb_offset = 16, location = PB_OUT_AMBIENT) out vec4 v_ambient;

void main() {
  PbVertex parent = fine_vertices[in_parent];
  float t = pb_morph_weight(u_morph_start, u_inv_zone, length(u_eye - in_fine_position_u.xyz));
  vec4 position_u = pb_morph(in_fine_position_u, parent.position_u, t);
  vec4 normal_v = pb_morph(in_fine_normal_v, parent.normal_v, t);
  v_position = position_u.xyz;
  v_normal = normal_v.xyz;
  v_uv = vec2(position_u.w, normal_v.w);
  v_continuous_lod = float(u_lod) + t;
  v_ambient = u_has_ambient != 0 ? pb_morph(in_fine_ambient, fine_ambient[in_parent], t) : vec4(0.0, 0.0, 0.0, 1.0);
  gl_Position = u_view_projection * vec4(position_u.xyz, 1.0);
}
