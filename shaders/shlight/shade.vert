#version 450 core
// shlight: per-vertex AO and bent normal to the fragment shader (world space).
#include "shlight_interface.h"

layout(location = SHL_ATTRIB_POSITION_AO) in vec4 a_position_ao;
layout(location = SHL_ATTRIB_BENT_NORMAL) in vec3 a_bent_normal;
layout(location = SHL_ATTRIB_NORMAL) in vec3 a_normal;

layout(location = SHL_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = SHL_UNIFORM_MODEL) uniform mat4 u_model;  // rigid with uniform scale

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_bent_normal;
layout(location = 3) out float v_ao;

void main() {
  vec4 world = u_model * vec4(a_position_ao.xyz, 1.0);
  v_world = world.xyz;
  v_normal = mat3(u_model) * a_normal;
  v_bent_normal = mat3(u_model) * a_bent_normal;
  v_ao = a_position_ao.w;
  gl_Position = u_view_projection * world;
}
