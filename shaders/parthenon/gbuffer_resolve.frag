#version 450 core
// The G-buffer from a visibility buffer (parthenon/gbuffer.glsl, pipeline/visibility.glsl).
#define PARTHENON_VISIBILITY 1
#include "parthenon/gbuffer.glsl"
