#version 450 core
// Penumbra mask for the selective edge blur (the talk: "Selective post process
// blurring of shadow edges, computation culling with early-z"): a pixel whose
// shadow factor differs from a neighbour's by more than the threshold survives
// and its stencil is set; every other pixel is discarded, so the blur pass that
// follows, stencil-tested, never runs there.
#include "shadows/shadows_interface.h"

layout(binding = SHADOWS_UNIT_HISTORY) uniform sampler2D u_history;  // this frame's: the factor in w
layout(location = SHADOWS_UNIFORM_EDGE_THRESHOLD) uniform float u_threshold;

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const ivec2 last = textureSize(u_history, 0) - 1;
  const float c = texelFetch(u_history, p, 0).w;
  float lo = c, hi = c;
  for (int i = 0; i < 4; ++i) {
    const ivec2 o = ivec2(i == 0 ? 1 : i == 1 ? -1 : 0, i == 2 ? 1 : i == 3 ? -1 : 0) * 2;
    const float v = texelFetch(u_history, clamp(p + o, ivec2(0), last), 0).w;
    lo = min(lo, v);
    hi = max(hi, v);
  }
  if (hi - lo <= u_threshold) discard;
}
