#version 450 core
#include "occlusion_interface.h"
#include "common/lighting.glsl"

layout(location = 0) in vec3 v_normal;

layout(location = OCCLUSION_UNIFORM_ALBEDO) uniform vec3 u_albedo;            // linear
layout(location = OCCLUSION_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;  // unit, world space

layout(location = 0) out vec4 out_color;

void main() { out_color = vec4(linear_to_srgb(lambert(u_albedo, v_normal, u_to_light)), 1.0); }
