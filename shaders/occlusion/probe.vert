#version 450 core
// A probe: the unit cube stretched over a cluster's box. Drawn with colour and
// depth writes off inside an occlusion query (the talk's "probing quad").
#include "occlusion_interface.h"

layout(location = OCCLUSION_ATTRIB_CORNER) in vec3 in_corner;  // in [0,1]^3

layout(location = OCCLUSION_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = OCCLUSION_UNIFORM_BOX_MIN) uniform vec3 u_box_min;
layout(location = OCCLUSION_UNIFORM_BOX_MAX) uniform vec3 u_box_max;

void main() { gl_Position = u_view_projection * vec4(mix(u_box_min, u_box_max, in_corner), 1.0); }
