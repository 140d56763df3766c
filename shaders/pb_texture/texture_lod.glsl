// Texture LOD of progressive buffers (Sander & Mitchell 2005, the talk's "Texture
// LOD"): LOD i's texture is mip level i of the cluster's texture, blended towards
// level i + 1 by the vertex geomorph weight t, so the texture morphs with the
// geometry and nothing pops at a buffer switch (t = 1 there, then t = 0 at i + 1).
#ifndef ICTINUS_PBT_TEXTURE_LOD_GLSL
#define ICTINUS_PBT_TEXTURE_LOD_GLSL
#include "pb_texture/pbt_interface.h"

// The pixel's blend weight from continuous_lod = lod + t (the geomorph's
// interpolated v_continuous_lod), lod the buffer's LOD. Interpolating a weight that
// is 1 (or 0) at all three vertices can give 1 - 1 ulp; rounding to 2^-16 steps
// makes it exactly 1 (or 0) there, so a buffer switch shows exactly the coarser
// level, and moves t by at most 2^-17 elsewhere (invisible in 8 bits).
float pbt_blend_weight(float continuous_lod, int lod) {
  return clamp(round((continuous_lod - float(lod)) * 65536.0) / 65536.0, 0.0, 1.0);
}

vec4 pbt_fetch(sampler2D s, vec2 uv, float continuous_lod, int lod, int blend) {
  if (blend == PBT_BLEND_HARDWARE) return texture(s, uv);
  float t = pbt_blend_weight(continuous_lod, lod);
  if (blend == PBT_BLEND_ONE_FETCH) return textureLod(s, uv, float(lod) + t);
  return mix(textureLod(s, uv, float(lod)), textureLod(s, uv, float(lod + 1)), t);
}

// The same on one layer of a texture array: uv_layer = (u, v, layer).
vec4 pbt_fetch(sampler2DArray s, vec3 uv_layer, float continuous_lod, int lod, int blend) {
  if (blend == PBT_BLEND_HARDWARE) return texture(s, uv_layer);
  float t = pbt_blend_weight(continuous_lod, lod);
  if (blend == PBT_BLEND_ONE_FETCH) return textureLod(s, uv_layer, float(lod) + t);
  return mix(textureLod(s, uv_layer, float(lod)), textureLod(s, uv_layer, float(lod + 1)), t);
}

#endif
