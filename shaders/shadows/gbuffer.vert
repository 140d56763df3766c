#version 450 core
// The sample's (and tests') scene pass: albedo, world normal and depth.
#include "shadows/shadows_interface.h"

layout(location = SHADOWS_ATTRIB_POSITION) in vec3 in_position;
layout(location = SHADOWS_ATTRIB_NORMAL) in vec3 in_normal;

layout(location = SHADOWS_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = SHADOWS_UNIFORM_MODEL) uniform mat4 u_model;

layout(location = 0) out vec3 v_normal;

void main() {
  v_normal = mat3(transpose(inverse(u_model))) * in_normal;
  gl_Position = u_view_projection * (u_model * vec4(in_position, 1.0));
}
