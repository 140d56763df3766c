#version 450 core
// videosky: a full-screen triangle at the far plane (the sky behind everything), or
// over a paraboloid target (the reference output).
layout(location = 0) out vec2 v_ndc;

void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  v_ndc = p;
  gl_Position = vec4(p, 1.0, 1.0);
}
