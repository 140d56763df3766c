// ictinus/pb_texture/texture_lod.hpp: the runtime math of texture LOD for
// progressive buffers (Sander & Mitchell 2005; the talk's "Texture LOD" and its
// "possible improvement"). Header-only, GLM-free, no allocation;
// shaders/pb_texture/texture_lod.glsl is the same math on the GPU.
//
// A cluster drawn from LOD `lod`'s buffer with vertex geomorph weight t (0: the
// vertex itself, 1: its parent in LOD + 1; LodBands::morph_weight)
// shows its texture at continuous level lod + t:
//   two fetches  mix(texture(LOD), texture(LOD + 1), t): the talk;
//   one fetch    one trilinear fetch at mip level lod + t of one mipmapped
//                texture whose level i is LOD i's texture: the improvement.
// Both are the same blend; at a buffer switch (t = 1 in LOD i, t = 0 in LOD i + 1)
// both show exactly LOD i + 1's texture, so no texel pops or shifts.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace ictinus::pb_texture {

// The pixel's blend weight from the interpolated lod + t. A weight that is 1 (or
// 0) at all three vertices can interpolate to 1 - 1 ulp; rounding to 2^-16 steps
// makes it exactly 1 (or 0) there and moves it by at most 2^-17 elsewhere.
inline float blend_weight(float continuous_lod, int lod) {
  return std::clamp(std::round((continuous_lod - float(lod)) * 65536.0f) / 65536.0f, 0.0f, 1.0f);
}

// The one-fetch variant's mip level.
inline float mip_level(float continuous_lod, int lod) { return float(lod) + blend_weight(continuous_lod, lod); }

// Side of LOD `lod`'s texture for a LOD 0 side `size` (a power of two >= 2^lod):
// each coarser LOD has exactly 1/4 of the texels.
inline int lod_side(int size, int lod) { return size >> lod; }
inline std::size_t lod_texels(int size, int lod) {
  return std::size_t(lod_side(size, lod)) * std::size_t(lod_side(size, lod));
}

}  // namespace ictinus::pb_texture
