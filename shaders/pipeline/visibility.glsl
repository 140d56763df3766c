// A visibility buffer's resolve (pipeline_gl's GlStreamer::resolve): a fragment
// shader over the full screen includes this file and calls vis_surface(), which
// gives what the progressive buffers' vertex shaders would have given the pixel
// (geomorph.vert, cbh/coarse.vert) and, where the buffer is textured, its texels at
// the pixel's texture LOD; the including shader shades that (its material) and
// writes its outputs.
//
// Per pixel: the id (visibility_interface.h) names the draw record and the triangle;
// the record names the page, the first index and the base vertex; the three vertices
// are read from the pages' shared buffer (fine, coarse, ambient streams) and
// geomorphed exactly as geomorph.vert does; the barycentrics are the pixel centre's,
// perspective-correct, in the triangle the geometry pass rasterized
// (vis_barycentrics). Each pass resolves the pixels of one stencil value: one texture
// page (or the untextured buffers, or the coarse buffer), bound to fixed units.
#ifndef ICTINUS_PIPELINE_VISIBILITY_GLSL
#define ICTINUS_PIPELINE_VISIBILITY_GLSL
#include "pb_geometry/pb_interface.h"
#include "pb_geometry/lod.glsl"
#include "pb_texture/pbt_interface.h"
#include "pb_texture/texture_lod.glsl"
#include "pipeline/visibility_interface.h"

// The stencil test before the shader, whatever it discards: each pass runs only on its
// own pixels (llvmpipe tests late in a shader that may discard, and shades them all).
layout(early_fragment_tests) in;

layout(binding = VIS_UNIT_IDS) uniform usampler2D u_vis_ids;
layout(binding = VIS_UNIT_GEOMETRY) uniform usamplerBuffer u_vis_geometry;
layout(binding = VIS_UNIT_ALBEDO) uniform sampler2DArray u_vis_albedo;  // sRGB: reads linear
layout(binding = VIS_UNIT_NORMAL) uniform sampler2DArray u_vis_normal;
layout(binding = VIS_UNIT_ATLAS_ALBEDO) uniform sampler2D u_vis_atlas_albedo;
layout(binding = VIS_UNIT_ATLAS_NORMAL) uniform sampler2D u_vis_atlas_normal;
layout(std430, binding = VIS_BINDING_RECORDS) readonly buffer VisRecords { uvec4 vis_records[]; };
layout(std430, binding = VIS_BINDING_COARSE_VERTICES) readonly buffer VisCoarseVertices { vec4 vis_coarse_vertices[]; };
layout(std430, binding = VIS_BINDING_COARSE_INDICES) readonly buffer VisCoarseIndices { uint vis_coarse_indices[]; };
layout(std430, binding = VIS_BINDING_COARSE_AMBIENT) readonly buffer VisCoarseAmbient { vec4 vis_coarse_ambient[]; };

layout(location = PB_UNIFORM_VIEW_PROJECTION) uniform mat4 u_vis_view_projection;
layout(location = PB_UNIFORM_EYE) uniform vec3 u_vis_eye;
layout(location = PB_UNIFORM_LOD_COUNT) uniform int u_vis_lod_count;
layout(location = PB_UNIFORM_MORPH_STARTS) uniform float u_vis_morph_starts[PB_MAX_LODS];
layout(location = PB_UNIFORM_INV_ZONES) uniform float u_vis_inv_zones[PB_MAX_LODS];
layout(location = PBT_UNIFORM_BLEND) uniform int u_vis_blend;
layout(location = VIS_UNIFORM_TAG) uniform uint u_vis_tag;
layout(location = VIS_UNIFORM_VIEWPORT) uniform vec2 u_vis_viewport;
layout(location = VIS_UNIFORM_PASS) uniform int u_vis_pass;
layout(location = VIS_UNIFORM_HAS_AMBIENT) uniform int u_vis_has_ambient;
layout(location = VIS_UNIFORM_STREAMS) uniform uvec4 u_vis_streams[VIS_MAX_PAGES];

// What the pixel shows, as the vertex shaders' outputs interpolated there.
struct VisSurface {
  vec3 position;         // the package's space (v_position)
  vec3 normal;           // interpolated, not normalized (v_normal)
  vec2 uv;               // v_uv
  float continuous_lod;  // lod + t (v_continuous_lod)
  vec4 ambient;          // bent normal, AO (v_ambient): (0, 0, 0, 1) without ambient
  bool textured;         // albedo and normal_map hold the buffer's texels
  vec4 albedo;           // linear (sRGB texture)
  vec4 normal_map;       // as stored: n * 0.5 + 0.5
};

// One vertex: PbVertex's two vec4s (position.xyz + u, normal.xyz + v) and its ambient.
struct VisVertex {
  vec4 position_u, normal_v, ambient;
};

// The triangle's fine and coarse vertices: 16-byte texels of the shared buffer
// (a PbVertex is two, an ambient value one; u32 indices four to a texel).
void vis_read_buffer(uint page, uint first_index, uint primitive, uint base_vertex, out VisVertex fine[3],
                     out VisVertex coarse[3]) {
  const uint i = first_index + 3u * primitive;
  const uvec4 a = texelFetch(u_vis_geometry, int(i >> 2)), b = texelFetch(u_vis_geometry, int((i >> 2) + 1u));
  const uint words[8] = uint[8](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w);
  const uvec4 streams = u_vis_streams[page];
  for (int k = 0; k < 3; ++k) {
    const int v = int(base_vertex + words[(i & 3u) + uint(k)]);
    fine[k].position_u = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.x) + 2 * v));
    fine[k].normal_v = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.x) + 2 * v + 1));
    coarse[k].position_u = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.y) + 2 * v));
    coarse[k].normal_v = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.y) + 2 * v + 1));
    fine[k].ambient = coarse[k].ambient = vec4(0.0, 0.0, 0.0, 1.0);
    if (u_vis_has_ambient != 0) {
      fine[k].ambient = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.z) + v));
      coarse[k].ambient = uintBitsToFloat(texelFetch(u_vis_geometry, int(streams.w) + v));
    }
  }
}

// The perspective-correct barycentrics of the pixel centre in the triangle whose
// clip-space corners are `clip`, in homogeneous 2D (Olano and Greer 1997): a point
// b0 V0 + b1 V1 + b2 V2 of the triangle has clip coordinates sum b_i clip_i, which the
// pixel's ray holds at (x, y, w) proportional to (ndc.x, ndc.y, 1); so b solves a
// 3x3 system, up to scale. No division by a corner's w: corners behind the eye (a
// triangle the rasterizer clipped) are as exact as any.
vec3 vis_barycentrics(vec4 clip[3]) {
  const vec3 q = vec3(gl_FragCoord.xy / u_vis_viewport * 2.0 - 1.0, 1.0);
  const vec3 c0 = clip[0].xyw, c1 = clip[1].xyw, c2 = clip[2].xyw;
  const vec3 b = vec3(dot(cross(c1, c2), q), dot(cross(c2, c0), q), dot(cross(c0, c1), q));
  // The rasterizer's fixed point and this float solve can disagree by far more than a
  // pixel on a sliver triangle (nearly singular): clamped into the triangle, the
  // attributes stay within its corners'.
  const vec3 inside = max(b / (b.x + b.y + b.z), vec3(0.0));
  return inside / (inside.x + inside.y + inside.z);
}

// False where the pixel is not this resolve's: another streamer's (one stencil value
// may be both's).
bool vis_surface(out VisSurface s) {
  s.textured = false;
  s.albedo = s.normal_map = vec4(0.0);
  const uvec2 id = texelFetch(u_vis_ids, ivec2(gl_FragCoord.xy), 0).xy;
  if ((id.x >> VIS_TAG_SHIFT) != u_vis_tag) return false;
  const uint r = id.x & VIS_RECORD_MASK;
  const uvec4 record = vis_records[2u * r];
  const vec3 offset = uintBitsToFloat(vis_records[2u * r + 1u].xyz);
  const bool coarse_pass = u_vis_pass >= VIS_PASS_COARSE;
  const int lod = int(record.z) % PB_MAX_LODS;
  const uint layer = record.z / uint(PB_MAX_LODS);

  vec4 position_u[3], normal_v[3], ambient[3];
  float continuous_lod[3];
  if (coarse_pass) {
    // The coarse buffer's coarsest LOD: the vertices themselves (cbh/coarse.vert).
    const uint i = record.x + 3u * id.y;
    for (int k = 0; k < 3; ++k) {
      const uint v = vis_coarse_indices[i + uint(k)];
      position_u[k] = vis_coarse_vertices[2u * v];
      normal_v[k] = vis_coarse_vertices[2u * v + 1u];
      ambient[k] = u_vis_has_ambient != 0 ? vis_coarse_ambient[v] : vec4(0.0, 0.0, 0.0, 1.0);
      continuous_lod[k] = float(u_vis_lod_count - 1);
    }
  } else {
    VisVertex fine[3], coarse[3];
    vis_read_buffer(record.w, record.x, id.y, record.y, fine, coarse);
    // geomorph.vert's morph, vertex by vertex: the same float expressions.
    const vec3 eye = u_vis_eye - offset;
    for (int k = 0; k < 3; ++k) {
      const float t = pb_morph_weight(u_vis_morph_starts[lod], u_vis_inv_zones[lod],
                                      length(eye - fine[k].position_u.xyz));
      position_u[k] = pb_morph(fine[k].position_u, coarse[k].position_u, t);
      normal_v[k] = pb_morph(fine[k].normal_v, coarse[k].normal_v, t);
      ambient[k] = pb_morph(fine[k].ambient, coarse[k].ambient, t);
      continuous_lod[k] = float(lod) + t;
    }
  }
  vec4 clip[3];
  for (int k = 0; k < 3; ++k) clip[k] = u_vis_view_projection * vec4(position_u[k].xyz + offset, 1.0);
  const vec3 b = vis_barycentrics(clip);
  const vec4 pu = b.x * position_u[0] + b.y * position_u[1] + b.z * position_u[2];
  const vec4 nv = b.x * normal_v[0] + b.y * normal_v[1] + b.z * normal_v[2];
  s.position = pu.xyz;
  s.normal = nv.xyz;
  s.uv = vec2(pu.w, nv.w);
  s.continuous_lod = dot(b, vec3(continuous_lod[0], continuous_lod[1], continuous_lod[2]));
  s.ambient = b.x * ambient[0] + b.y * ambient[1] + b.z * ambient[2];

  if (u_vis_pass == VIS_PASS_COARSE_TEXTURED) {  // the atlas' one level is the coarsest LOD's texture
    s.textured = true;
    s.albedo = pbt_fetch(u_vis_atlas_albedo, s.uv, 0.0, 0, u_vis_blend);
    s.normal_map = pbt_fetch(u_vis_atlas_normal, s.uv, 0.0, 0, u_vis_blend);
  } else if (u_vis_pass == VIS_PASS_TEXTURED) {
    // streaming/buffer_texture.glsl's fetch: level lod + t of the chain is level t of the layer.
    s.textured = true;
    const vec3 uv_layer = vec3(s.uv, float(layer));
    const float relative_lod = s.continuous_lod - float(lod);
    s.albedo = pbt_fetch(u_vis_albedo, uv_layer, relative_lod, 0, u_vis_blend);
    s.normal_map = pbt_fetch(u_vis_normal, uv_layer, relative_lod, 0, u_vis_blend);
  }
  return true;
}

#endif
