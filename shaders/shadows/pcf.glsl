// Rotated Poisson-disk PCF with receiver-plane depth bias:
// include/ictinus/shadows/pcf.hpp (receiver_plane) in GLSL. Keep the two in step.
#ifndef ICTINUS_SHADOWS_PCF_GLSL
#define ICTINUS_SHADOWS_PCF_GLSL

struct ReceiverPlane {
  vec2 gradient;  // window depth per texel of offset
  float bias;
};

// bias_params: (constant_texels, slope_texels, max_slope); texel_to_window:
// texel_world / depth_range.
ReceiverPlane receiver_plane(vec3 bias_params, vec3 light_normal, float texel_to_window) {
  const float nz = max(light_normal.z, 1e-4);
  vec2 slope = light_normal.xy / nz;
  const float len = length(slope);
  if (len > bias_params.z) slope *= bias_params.z / len;
  ReceiverPlane r;
  r.gradient = slope * texel_to_window;
  r.bias = (bias_params.x + bias_params.y * min(len, bias_params.z)) * texel_to_window;
  return r;
}

// The fraction of `count` taps (taps[first .. first + count - 1], unit disk, scaled by
// `radius` texels and rotated by `rotation` = (cos, sin)) at which the receiver at
// map position `map_uv` (0..1) and window depth `depth` is lit. Each tap is a
// bilinear 2x2 hardware comparison (GL_LINEAR on a depth-compare texture).
float pcf(sampler2DShadow map, vec2 map_uv, float depth, ReceiverPlane plane, vec2 taps[SHADOWS_MAX_TAPS],
          int first, int count, float radius, vec2 rotation, float map_size) {
  const mat2 rotate = mat2(rotation.x, rotation.y, -rotation.y, rotation.x);
  float lit = 0.0;
  for (int i = 0; i < count; ++i) {
    const vec2 offset = rotate * taps[first + i] * radius;  // texels
    const float reference = depth + dot(plane.gradient, offset) - plane.bias;
    lit += texture(map, vec3(map_uv + offset / map_size, reference));
  }
  return lit / float(count);
}

#endif
