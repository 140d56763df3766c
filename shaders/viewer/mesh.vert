#version 450 core
#include "viewer_interface.h"

layout(location = VIEWER_ATTRIB_POSITION) in vec3 in_position;
layout(location = VIEWER_ATTRIB_NORMAL) in vec3 in_normal;
layout(location = VIEWER_ATTRIB_UV) in vec2 in_uv;
layout(location = VIEWER_ATTRIB_COLOR) in vec4 in_color;

layout(location = VIEWER_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec4 v_color;
layout(location = 3) out vec3 v_position;  // world space, for backfaces.geom

void main() {
  v_normal = in_normal;
  v_uv = in_uv;
  v_color = in_color;
  v_position = in_position;
  gl_Position = u_view_projection * vec4(in_position, 1.0);
}
