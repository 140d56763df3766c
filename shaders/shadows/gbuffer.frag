#version 450 core
#include "shadows/shadows_interface.h"

layout(location = 0) in vec3 v_normal;

layout(location = SHADOWS_UNIFORM_ALBEDO) uniform vec3 u_albedo;
layout(location = SHADOWS_UNIFORM_OBJECT_ID) uniform int u_object_id;

layout(location = 0) out vec4 out_albedo;
layout(location = 1) out vec4 out_normal;  // world normal * 0.5 + 0.5, object id / 255

void main() {
  // Two-sided: a face seen from behind shades with its normal towards the eye.
  const vec3 n = normalize(gl_FrontFacing ? v_normal : -v_normal);
  out_albedo = vec4(u_albedo, 1.0);
  out_normal = vec4(n * 0.5 + 0.5, float(u_object_id) / 255.0);
}
