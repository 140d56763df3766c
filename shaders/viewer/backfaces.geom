#version 450 core
// The backfaces view's facing test (see common/facing.glsl); passes the
// vertex shader's outputs through unchanged.
#include "viewer_interface.h"
#include "common/facing.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

layout(location = 0) in vec3 v_normal[];
layout(location = 1) in vec2 v_uv[];
layout(location = 2) in vec4 v_color[];
layout(location = 3) in vec3 v_position[];

layout(location = 0) out vec3 g_normal;
layout(location = 1) out vec2 g_uv;
layout(location = 2) out vec4 g_color;
layout(location = 3) out vec3 g_position;
layout(location = 4) flat out int g_back_facing;

layout(location = VIEWER_UNIFORM_EYE) uniform vec3 u_eye;

void main() {
  int back = world_back_facing(v_position[0], v_position[1], v_position[2], u_eye);
  for (int i = 0; i < 3; ++i) {
    g_normal = v_normal[i];
    g_uv = v_uv[i];
    g_color = v_color[i];
    g_position = v_position[i];
    g_back_facing = back;
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
  }
  EndPrimitive();
}
