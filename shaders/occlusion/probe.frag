#version 450 core
// Probes write nothing (colour masked off); the debug view draws the same boxes
// as wireframe in u_color.
#include "occlusion_interface.h"

layout(location = OCCLUSION_UNIFORM_COLOR) uniform vec4 u_color;

layout(location = 0) out vec4 out_color;

void main() { out_color = u_color; }
