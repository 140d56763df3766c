#version 450 core
// Shadow casters into the shadow map: depth only, one model matrix per draw.
#include "shadows/shadows_interface.h"

layout(location = SHADOWS_ATTRIB_POSITION) in vec3 in_position;

layout(location = SHADOWS_UNIFORM_VIEW_PROJECTION) uniform mat4 u_light_view_projection;
layout(location = SHADOWS_UNIFORM_MODEL) uniform mat4 u_model;

void main() { gl_Position = u_light_view_projection * (u_model * vec4(in_position, 1.0)); }
