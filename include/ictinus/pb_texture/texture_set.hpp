// ictinus/pb_texture/texture_set.hpp: the per-cluster textures of progressive
// buffers as plain data, the layout pb_texture_bake bakes (bake.hpp: one square
// texture per cluster, LOD i = mip level i), packages store and pb_texture_gl
// uploads. Runtime header (core only).
#pragma once

#include <ictinus/core/image.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace ictinus::pb_texture {

struct ClusterTexture {
  int size = 0;                // LOD 0 side, a power of two >= 2^(lod_count - 1)
  std::vector<Image8> albedo;  // per LOD: (size >> lod)^2 RGBA, sRGB-encoded colour, alpha 255
  std::vector<Image8> normal;  // per LOD: object-space unit normal n as RGBA (n * 0.5 + 0.5) * 255
  std::vector<Image8>
      occlusion;  // per LOD: half-resolution ambient occlusion ((size >> lod) / 2)^2, or empty when not baked
  std::size_t chart_texels = 0;  // LOD 0 texels whose centre lies inside the chart
  float stretch = 1.0f;  // the largest optimized L2 stretch of its charts (Chart::stretch), for views and reports
};

struct TextureSet {
  int lod_count = 0;
  std::vector<ClusterTexture> clusters;  // clusters[c]: cluster c (ChartSet::chart_cluster)
  double seconds = 0.0;

  // Sum of chart_texels / sum of size^2 (LOD 0).
  double efficiency() const {
    double chart = 0.0, all = 0.0;
    for (const ClusterTexture& c : clusters) {
      chart += double(c.chart_texels);
      all += double(c.size) * double(c.size);
    }
    return all > 0.0 ? chart / all : 0.0;
  }

  // LOD `lod`'s texels over all clusters.
  std::size_t texels(int lod) const {
    std::size_t sum = 0;
    for (const ClusterTexture& c : clusters)
      if (lod < int(c.albedo.size()))
        sum += std::size_t(c.albedo[std::size_t(lod)].width) * c.albedo[std::size_t(lod)].height;
    return sum;
  }
};

// sRGB transfer (IEC 61966-2-1), per channel, in [0, 1].
inline float srgb_encode(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}
inline float srgb_decode(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
}

}  // namespace ictinus::pb_texture
