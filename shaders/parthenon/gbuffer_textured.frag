#version 450 core
// The G-buffer with the baked textures at their texture LOD (parthenon/gbuffer.glsl).
#define PARTHENON_TEXTURED 1
#include "parthenon/gbuffer.glsl"
