// Simple lighting for viewers and debug output: one directional light plus a
// constant ambient. (The demo's SH ambient and sun live in shaders/shlight.)
#ifndef ICTINUS_LIGHTING_GLSL
#define ICTINUS_LIGHTING_GLSL

// Ambient keeps every lit pixel at least 25% of its albedo: never black, so
// coverage tests can tell geometry from the background.
const float kAmbient = 0.25;

vec3 lambert(vec3 albedo, vec3 n, vec3 to_light) {
  return albedo * (kAmbient + (1.0 - kAmbient) * max(dot(normalize(n), to_light), 0.0));
}

vec3 linear_to_srgb(vec3 c) {
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

#endif
