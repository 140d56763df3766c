// Colours of the debug views, shared by every module's shaders.
#ifndef ICTINUS_DEBUG_COLORS_GLSL
#define ICTINUS_DEBUG_COLORS_GLSL

// A back face seen through a crack or a hole. Pure magenta never comes out of
// lighting, so a test counts these pixels exactly.
const vec3 kBackfaceMagenta = vec3(1.0, 0.0, 1.0);

vec3 normal_color(vec3 n) { return 0.5 * normalize(n) + 0.5; }

#endif
