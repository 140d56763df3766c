#version 450 core
// The occlusion sample's shapes: one mesh per shape, placed by a model matrix.
#include "occlusion_interface.h"

layout(location = OCCLUSION_ATTRIB_POSITION) in vec3 in_position;
layout(location = OCCLUSION_ATTRIB_NORMAL) in vec3 in_normal;

layout(location = OCCLUSION_UNIFORM_SCENE_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = OCCLUSION_UNIFORM_MODEL) uniform mat4 u_model;

layout(location = 0) out vec3 v_normal;

void main() {
  // Models are translations with positive scales: the inverse transpose keeps the
  // direction after normalization.
  v_normal = mat3(transpose(inverse(u_model))) * in_normal;
  gl_Position = u_view_projection * (u_model * vec4(in_position, 1.0));
}
