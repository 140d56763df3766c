#version 450 core
// One triangle over the whole target, from gl_VertexID alone (no vertex buffer).
layout(location = 0) out vec2 v_uv;

void main() {
  const vec2 corner = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  v_uv = corner;
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
