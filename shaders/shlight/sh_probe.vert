#version 450 core
// Evaluates sh.glsl at each vertex's normal and hands the result to transform
// feedback: the GLSL side of the CPU/GPU agreement test (tests/shlight_gl).
#include "shlight_interface.h"
#include "sh.glsl"

layout(location = SHL_ATTRIB_NORMAL) in vec3 a_normal;
layout(std140, binding = SHL_BINDING_PROBE) uniform ShProbe {
  ShCartesian u_sh;
};
layout(xfb_buffer = 0, xfb_offset = 0, location = 0) out vec3 v_value;

void main() {
  v_value = sh_evaluate(u_sh, a_normal);
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
