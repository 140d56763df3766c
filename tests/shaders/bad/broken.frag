#version 450 core
#include "broken_include.glsl"
layout(location = 0) out vec4 out_color;
void main() { out_color = vec4(tint(), 1.0); }
