// The drawn buffer's texture in a fragment shader after pb_geometry/geomorph.vert or
// cbh/coarse.vert (streaming's textured buffers): its LOD and how to address it.
//   PB_BATCHED (the streamer's multi-draws): each buffer's two-level texture is a
//     layer of a texture array (a texture page); the draw's LOD and layer come flat
//     from the vertex shader (PB_OUT_DRAW).
//   otherwise (the CBH atlas, pb_texture's renderer): a 2D texture, the LOD a uniform.
// PBT_TEXTURE declares a sampler, pbt_buffer_fetch reads it at the pixel's texture LOD
// (texture_lod.glsl): level 0 of the bound texture is the drawn buffer's LOD.
#ifndef ICTINUS_STREAMING_BUFFER_TEXTURE_GLSL
#define ICTINUS_STREAMING_BUFFER_TEXTURE_GLSL
#include "pb_geometry/pb_interface.h"
#include "pb_texture/pbt_interface.h"
#include "pb_texture/texture_lod.glsl"

#ifdef PB_BATCHED
layout(location = PB_OUT_DRAW) flat in ivec2 v_draw;
#define PBT_TEXTURE sampler2DArray
int pbt_buffer_lod() { return v_draw.x; }
#else
layout(location = PB_UNIFORM_LOD) uniform int u_lod;
#define PBT_TEXTURE sampler2D
int pbt_buffer_lod() { return u_lod; }
#endif

// texture_lod.glsl's pbt_fetch at continuous LOD `continuous_lod` of the cluster's
// chain: level lod + t there is level t here. pbt_blend_weight(lod + t - lod, 0) is
// the same float expression as pbt_blend_weight(lod + t, lod), so the same blend.
vec4 pbt_buffer_fetch(PBT_TEXTURE s, vec2 uv, float continuous_lod, int blend) {
  float relative_lod = continuous_lod - float(pbt_buffer_lod());
#ifdef PB_BATCHED
  return pbt_fetch(s, vec3(uv, float(v_draw.y)), relative_lod, 0, blend);
#else
  return pbt_fetch(s, uv, relative_lod, 0, blend);
#endif
}

#endif
