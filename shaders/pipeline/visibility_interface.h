// Locations shared by pipeline_gl's visibility buffer (GlStreamer with
// StreamerOptions::visibility_tag) and its shaders (pipeline/visibility.frag,
// pipeline/visibility.glsl). Plain #defines: valid in C++ and GLSL.
//
// The geometry pass writes, per pixel, id = (tag << VIS_TAG_SHIFT | record,
// gl_PrimitiveID) into an RG32UI target: the record is the draw command (one per
// command of every multi-draw, in the frame's order), the primitive its triangle.
// 0 is no geometry (the clear value): tags are 1 .. 255, one per streamer.
#ifndef ICTINUS_VISIBILITY_INTERFACE_H
#define ICTINUS_VISIBILITY_INTERFACE_H

#define VIS_TAG_SHIFT 24
#define VIS_RECORD_MASK 0xffffffu

// A record: two uvec4s (VisRecord on the C++ side).
//   x: first index (elements of the page buffer, or of the coarse buffer's indices)
//   y: base vertex (elements of each stream's section)
//   z: PB_DRAW_ID(lod, texture layer)
//   w: kind | buffer page << 8 | texture page << 20 (VIS_NO_TEXTURE: untextured)
//   then the instance's offset (float bits xyz), 0.
#define VIS_KIND_BUFFER 0u  // a progressive buffer in a buffer page
#define VIS_KIND_COARSE 1u  // a range of the coarse buffer (the CBH's far clusters, the unavailable ones)
#define VIS_NO_TEXTURE 0xfffu

// The resolve pass (a full-screen triangle per group of pages).
#define VIS_BINDING_RECORDS 0         // storage blocks
#define VIS_BINDING_COARSE_VERTICES 1  // the coarse buffer: PbVertex, 8 words each
#define VIS_BINDING_COARSE_INDICES 2
#define VIS_BINDING_COARSE_AMBIENT 3   // vec4 each, when the package has ambient
#define VIS_BINDING_PAGES 4            // buffer pages: VIS_BINDING_PAGES + slot
#define VIS_PAGE_SLOTS 12              // 4 + 12 = llvmpipe's 16 fragment storage blocks

#define VIS_UNIT_IDS 0           // usampler2D: the ids
#define VIS_UNIT_ATLAS_ALBEDO 1  // the coarse buffer's atlas, when textured
#define VIS_UNIT_ATLAS_NORMAL 2
#define VIS_UNIT_ALBEDO 3  // texture pages' albedo arrays: VIS_UNIT_ALBEDO + slot
#define VIS_TEXTURE_SLOTS 14
#define VIS_UNIT_NORMAL (VIS_UNIT_ALBEDO + VIS_TEXTURE_SLOTS)  // their normal maps: 17 .. 30

// The resolve's own uniforms (the application's material takes PB_UNIFORM_APPLICATION..;
// the progressive buffers' view projection, eye, LOD count, view mode, morph arrays and
// pb_texture's blend and normal-map switch keep their pb_interface.h locations).
#define VIS_UNIFORM_TAG 80
#define VIS_UNIFORM_VIEWPORT 81      // vec2: the target's size in pixels
#define VIS_UNIFORM_PAGE_BASE 82     // uint: the group's first buffer page (slot 0)
#define VIS_UNIFORM_TEXTURE_BASE 83  // uint: the group's first texture page (slot 0)
#define VIS_UNIFORM_HAS_AMBIENT 84   // int: the pages have ambient streams
#define VIS_UNIFORM_COARSE_TEXTURED 85  // int: the coarse buffer draws from its atlas
#define VIS_UNIFORM_STREAMS 86       // uvec4[VIS_PAGE_SLOTS]: each slot's streams' word offsets (fine, coarse, ambient, coarse ambient)

#endif
