// Locations shared by pipeline_gl's visibility buffer (GlStreamer with
// StreamerOptions::visibility_tag) and its shaders (pipeline/visibility.frag,
// pipeline/visibility.glsl). Plain #defines: valid in C++ and GLSL.
//
// The geometry pass writes, per pixel, id = (tag << VIS_TAG_SHIFT | record,
// gl_PrimitiveID) into an RG32UI target (the record is the draw command: one per
// command of every multi-draw, in the frame's order; the primitive its triangle), and
// the stencil value of what the command samples (VIS_STENCIL_*). 0 is no geometry
// (the clear value): tags are 1 .. 255, one per streamer. The resolve is one pass per
// stencil value drawn, which tests it: each pass binds one texture page, so no shader
// indexes an array of resources by a value that differs between pixels (llvmpipe
// runs such an index at the cost of every slot, or wrongly).
#ifndef ICTINUS_VISIBILITY_INTERFACE_H
#define ICTINUS_VISIBILITY_INTERFACE_H

#define VIS_TAG_SHIFT 24
#define VIS_RECORD_MASK 0xffffffu

// A record: two uvec4s (VisRecord on the C++ side).
//   x: first index (elements of the buffer pages' shared buffer, or of the coarse buffer's indices)
//   y: base vertex (elements of each stream's section)
//   z: PB_DRAW_ID(lod, texture layer)
//   w: the buffer page (0 for the coarse buffer: its pass knows what it reads)
//   then the instance's offset (float bits xyz), 0.
#define VIS_MAX_PAGES 64  // buffer pages a resolve reaches (their stream offsets are uniforms)

// Stencil values of the geometry pass (8 bits): a textured buffer's texture page + 1,
// then these two.
#define VIS_STENCIL_UNTEXTURED 254
#define VIS_STENCIL_COARSE 255
#define VIS_MAX_TEXTURE_PAGES 253

// The resolve pass.
#define VIS_UNIT_IDS 0        // usampler2D: the ids
#define VIS_UNIT_GEOMETRY 1   // usamplerBuffer (RGBA32UI): the buffer pages' shared buffer
#define VIS_UNIT_ALBEDO 2     // sampler2DArray: the pass's texture page
#define VIS_UNIT_NORMAL 3
#define VIS_UNIT_ATLAS_ALBEDO 4  // sampler2D: the coarse buffer's atlas
#define VIS_UNIT_ATLAS_NORMAL 5
#define VIS_BINDING_RECORDS 0  // storage blocks
#define VIS_BINDING_COARSE_VERTICES 1  // the coarse buffer: PbVertex, 8 words each
#define VIS_BINDING_COARSE_INDICES 2
#define VIS_BINDING_COARSE_AMBIENT 3   // vec4 each, when the package has ambient

// The resolve's own uniforms (the application's material takes PB_UNIFORM_APPLICATION..;
// the progressive buffers' view projection, eye, LOD count, view mode, light, morph
// arrays and pb_texture's blend and normal-map switch keep their pb_interface.h locations).
#define VIS_UNIFORM_TAG 80
#define VIS_UNIFORM_VIEWPORT 81     // vec2: the target's size in pixels
#define VIS_UNIFORM_PASS 82         // int: VIS_PASS_*
#define VIS_UNIFORM_HAS_AMBIENT 83  // int: the pages have ambient streams
#define VIS_UNIFORM_STREAMS 84      // uvec4[VIS_MAX_PAGES]: each page's streams, in 16-byte texels of the shared buffer (fine, coarse, ambient, coarse ambient)
#define VIS_PASS_TEXTURED 0         // progressive buffers with the bound texture page
#define VIS_PASS_UNTEXTURED 1
#define VIS_PASS_COARSE 2           // the coarse buffer: from the bound atlas where VIS_PASS_COARSE_TEXTURED
#define VIS_PASS_COARSE_TEXTURED 3

#endif
