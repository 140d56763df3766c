// The GLSL side of include/ictinus/core/lod.hpp: the same expression,
// with the per-draw constants computed once on the CPU (LodBands::morph), so a
// vertex shared by two clusters gets the same weight in both.
#ifndef ICTINUS_PB_LOD_GLSL
#define ICTINUS_PB_LOD_GLSL

float pb_morph_weight(float morph_start, float inv_zone, float distance) {
  return clamp((distance - morph_start) * inv_zone, 0.0, 1.0);
}

// mix(fine, parent, t) that is exactly `parent` at t = 1 and exactly `fine` at
// t = 0, whatever a driver's expansion of mix() (fine + t * (parent - fine) is not
// exact at t = 1): a buffer switch then shows bit-identical vertices.
vec4 pb_morph(vec4 fine, vec4 parent, float t) {
  return t >= 1.0 ? parent : (t <= 0.0 ? fine : mix(fine, parent, t));
}

// Red (finest) to green (coarsest), continuous in lod + t: the talk's LOD picture.
vec3 pb_lod_color(float continuous_lod, int lod_count) {
  float x = lod_count > 1 ? continuous_lod / float(lod_count - 1) : 0.0;
  return mix(vec3(1.0, 0.1, 0.1), vec3(0.1, 1.0, 0.1), clamp(x, 0.0, 1.0));
}

#endif
