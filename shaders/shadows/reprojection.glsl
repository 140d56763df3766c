// The reprojection cache's math: include/ictinus/shadows/reprojection.hpp in GLSL,
// function for function (Nehab et al. 2007). Keep the two in step.
#ifndef ICTINUS_SHADOWS_REPROJECTION_GLSL
#define ICTINUS_SHADOWS_REPROJECTION_GLSL

vec3 world_from_depth(mat4 inverse_view_projection, vec2 uv, float depth) {
  const vec4 p = inverse_view_projection * vec4(vec3(uv, depth) * 2.0 - 1.0, 1.0);
  return p.xyz / p.w;
}

struct Reprojected {
  vec2 uv;
  float view_depth;
  bool on_screen;
};

Reprojected reproject(mat4 previous_view_projection, vec3 world) {
  const vec4 clip = previous_view_projection * vec4(world, 1.0);
  Reprojected r;
  r.view_depth = clip.w;
  r.uv = vec2(0.0);
  r.on_screen = false;
  if (!(clip.w > 0.0)) return r;
  r.uv = clip.xy / clip.w * 0.5 + 0.5;
  r.on_screen = r.uv.x >= 0.0 && r.uv.x < 1.0 && r.uv.y >= 0.0 && r.uv.y < 1.0;
  return r;
}

ivec2 history_pixel(vec2 uv, ivec2 size) { return clamp(ivec2(floor(uv * vec2(size))), ivec2(0), size - 1); }

bool history_matches(float stored_view_depth, float expected_view_depth, float tolerance) {
  return stored_view_depth > 0.0 && abs(stored_view_depth - expected_view_depth) <= tolerance * expected_view_depth;
}

// (value, count) of one step of the recursive filter.
vec2 blend_history(vec2 history, float current, float max_count) {
  const float n = min(history.y + 1.0, max(max_count, 1.0));
  return vec2(history.x + (current - history.x) / n, n);
}

#endif
