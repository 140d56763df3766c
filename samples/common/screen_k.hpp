// samples/common/screen_k.hpp: the samples' default LOD distance scale k, the
// demo's rule: the screen's bound (LOD 0's edges, of mean length `edge`, span
// `pixels` pixels where LOD 0 ends, for `camera` over `height` pixels;
// LodBands::screen_k), raised to the smallest k that keeps the no-pop proof for
// clusters of radius `radius` at morph fraction `s` (LodBands::min_k). One line on
// stderr says which bound decided.
#pragma once

#include <ictinus/core/camera.hpp>
#include <ictinus/core/lod.hpp>

#include <algorithm>
#include <cstdio>
#include <string_view>

namespace ictinus::samples {

inline float screen_default_k(std::string_view program, float edge, const Camera& camera, int height, float pixels,
                              float radius, float s) {
  const float safe_k = LodBands::min_k(radius, s), screen_k = LodBands::screen_k(edge, camera.fov_y, height, pixels);
  const int n = int(program.size());
  if (screen_k >= safe_k)
    std::fprintf(stderr,
                 "%.*s: k %g: LOD 0's edges (mean %g) span %g pixels where LOD 0 ends (%d pixels high, %g degrees); "
                 "the safe k is %g\n",
                 n, program.data(), screen_k, edge, pixels, height, glm::degrees(camera.fov_y), safe_k);
  else
    std::fprintf(stderr,
                 "%.*s: k %g: the smallest safe k, for clusters of radius %g at s %g (LOD 0's edges, mean %g, would "
                 "span %g pixels at k %g)\n",
                 n, program.data(), safe_k, radius, s, edge, pixels, screen_k);
  return std::max(screen_k, safe_k);
}

}  // namespace ictinus::samples
