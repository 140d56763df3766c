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

struct HistoryFootprint {
  ivec2 base;
  vec2 fraction;
};

HistoryFootprint history_footprint(vec2 uv, ivec2 size) {
  const vec2 texel = uv * vec2(size) - 0.5;
  const vec2 base = floor(texel);
  return HistoryFootprint(ivec2(base), texel - base);
}

ivec2 footprint_pixel(HistoryFootprint f, int i, int j, ivec2 size) {
  return clamp(f.base + ivec2(i, j), ivec2(0), size - 1);
}

// The footprint's pixels in textureGather's order: (i, j) = (0, 1), (1, 1), (1, 0), (0, 0).
const vec4 kGatherI = vec4(0.0, 1.0, 1.0, 0.0);
const vec4 kGatherJ = vec4(1.0, 1.0, 0.0, 0.0);

// Where textureGather returns the footprint's four pixels: their shared corner.
vec2 footprint_gather_uv(HistoryFootprint f, ivec2 size) { return (vec2(f.base) + 1.0) / vec2(size); }

// reprojection.hpp's footprint_weight of the four pixels, in gather order.
vec4 footprint_weights(HistoryFootprint f) {
  return mix(vec4(1.0 - f.fraction.x), vec4(f.fraction.x), kGatherI) *
         mix(vec4(1.0 - f.fraction.y), vec4(f.fraction.y), kGatherJ);
}

// plane_view_depth at the centres of the footprint's four pixels, in gather order.
// The same math, four at once: the ray through a pixel is linear in its position
// (before the divide by w), and the depth s * dot(row3, ray) with s = dot(n, p - eye)
// / dot(n, ray) does not change when the ray is scaled, so each ray is taken scaled
// by its far point's w (> 0 for a perspective camera) and nothing is divided but s.
vec4 plane_view_depths(mat4 previous_inverse_view_projection, vec3 previous_eye, vec4 previous_row3,
                       HistoryFootprint f, ivec2 size, vec3 point, vec3 normal) {
  const mat4 inv = previous_inverse_view_projection;
  const vec2 scale = 2.0 / vec2(size);
  const vec4 far = inv * vec4((vec2(f.base) + 0.5) * scale - 1.0, 1.0, 1.0);
  const vec3 ray = far.xyz - previous_eye * far.w;
  const vec3 step_x = (inv[0].xyz - previous_eye * inv[0].w) * scale.x;
  const vec3 step_y = (inv[1].xyz - previous_eye * inv[1].w) * scale.y;
  const vec4 along = dot(normal, ray) + kGatherI * dot(normal, step_x) + kGatherJ * dot(normal, step_y);
  const vec4 depth_along = dot(previous_row3.xyz, ray) + kGatherI * dot(previous_row3.xyz, step_x) +
                           kGatherJ * dot(previous_row3.xyz, step_y);
  const vec4 s = dot(normal, point - previous_eye) / along;
  // Edge-on (along 0: s infinite or NaN) or behind the eye: no depth.
  return mix(vec4(0.0), s * depth_along, vec4(greaterThan(s, vec4(0.0))) * vec4(lessThan(abs(s), vec4(1e30))));
}

bool history_matches(float stored_view_depth, float expected_view_depth, float tolerance) {
  return stored_view_depth > 0.0 && expected_view_depth > 0.0 &&
         abs(stored_view_depth - expected_view_depth) <= tolerance * expected_view_depth;
}

const float kUnknownSubset = -1.0;
const float kMinFootprintWeight = 0.25;

struct SubsetGather {
  vec4 sum;
  vec4 weight;
};

void gather_add(inout SubsetGather g, vec4 stored_subsets, float w) {
  const vec4 known = vec4(greaterThanEqual(stored_subsets, vec4(0.0)));
  g.sum += known * w * stored_subsets;
  g.weight += known * w;
}
vec4 gather_result(SubsetGather g) {
  return mix(vec4(kUnknownSubset), g.sum / max(g.weight, vec4(1e-30)),
             vec4(greaterThanEqual(g.weight, vec4(kMinFootprintWeight))));
}

vec4 refresh_subset(vec4 subsets, int index, float current) {
  subsets[index] = current;
  return subsets;
}

// (mean of the known subsets, how many are known); 1 (lit) when none is.
vec2 subset_mean(vec4 subsets) {
  const vec4 known = vec4(greaterThanEqual(subsets, vec4(0.0)));
  const float n = dot(known, vec4(1.0));
  return vec2(n > 0.0 ? dot(known, subsets) / n : 1.0, n);
}

// (shadow factor, subsets known) of this frame: see reprojection.hpp.
vec2 combine_subsets(vec4 gathered, int index, float current) {
  const vec2 with_current = subset_mean(refresh_subset(gathered, index, current));
  if (gathered[index] < 0.0) return with_current;
  return vec2(clamp(subset_mean(gathered).x + (current - gathered[index]), 0.0, 1.0), with_current.y);
}

#endif
