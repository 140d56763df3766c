#version 450 core
// The edge blur, run only where edge_mask.frag set the stencil: a 5x5 Gaussian of
// the shadow factor whose weights drop to zero across depth discontinuities (a
// cross-bilateral filter on view depth), so shadow edges soften without bleeding
// from one surface onto another.
#include "shadows/shadows_interface.h"

// The stencil test before the shader, always: pixels outside the mask cost nothing.
layout(early_fragment_tests) in;

layout(binding = SHADOWS_UNIT_HISTORY) uniform sampler2D u_history;  // this frame's: view depth in x, factor in w
layout(location = SHADOWS_UNIFORM_BLUR_DEPTH_TOLERANCE) uniform float u_depth_tolerance;

layout(location = 0) out float out_final;

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const ivec2 last = textureSize(u_history, 0) - 1;
  const float centre_depth = texelFetch(u_history, p, 0).x;
  const float weights[3] = float[](0.4026, 0.2442, 0.0545);  // Gaussian, sigma = 1 pixel
  float sum = 0.0, total = 0.0;
  for (int y = -2; y <= 2; ++y)
    for (int x = -2; x <= 2; ++x) {
      const ivec2 q = clamp(p + ivec2(x, y), ivec2(0), last);
      const vec4 h = texelFetch(u_history, q, 0);
      const float w = weights[abs(x)] * weights[abs(y)] *
                      (abs(h.x - centre_depth) <= u_depth_tolerance * centre_depth ? 1.0 : 0.0);
      sum += w * h.w;
      total += w;
    }
  out_final = total > 0.0 ? sum / total : texelFetch(u_history, p, 0).w;
}
