#version 450 core
// The G-buffer with the procedural marble (parthenon/gbuffer.glsl).
#include "parthenon/gbuffer.glsl"
