#version 450 core
// Evaluates sh.glsl per pixel at the normal the pixel's octahedral coordinates
// encode (with sky.vert's full-screen triangle), into a float target: the
// fragment-stage side of the CPU/GPU agreement test (tests/shlight_gl).
#include "shlight_interface.h"
#include "sh.glsl"

layout(location = 0) in vec2 v_ndc;
layout(std140, binding = SHL_BINDING_PROBE) uniform ShProbe {
  ShCartesian u_sh;
};
layout(location = 0) out vec4 out_value;

// Octahedral decoding of [-1, 1]^2 to the unit sphere (Meyer et al. 2010).
vec3 octahedral_normal(vec2 e) {
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
  return normalize(n);
}

void main() {
  vec3 n = octahedral_normal(v_ndc);
  out_value = vec4(sh_evaluate(u_sh, n), 1.0);
}
