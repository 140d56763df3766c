// Locations shared by pb_geometry_gl (C++) and shaders/pb_geometry (GLSL).
// Vertex layout: ictinus::pb_geometry::PbVertex, 32 bytes = two vec4s
// (position.xyz, u) and (normal.xyz, v); static_assert'ed on the C++ side.
#ifndef ICTINUS_PB_INTERFACE_H
#define ICTINUS_PB_INTERFACE_H

#define PB_VERTEX_BYTES 32

// The uniform locations of the progressive-buffer program family: geomorph.vert,
// geomorph_parent_index.vert, cbh/coarse.vert and every fragment shader drawn after
// them (pb_geometry's, pb_texture's, streaming's, an application's). One registry,
// so no two parts of one program take the same location:
//    0 .. 15  pb_geometry (PB_UNIFORM_*; cbh_interface.h's CBH_UNIFORM_* are the same)
//   16 .. 31  pb_texture (PBT_UNIFORM_*, pbt_interface.h)
//   32 .. 63  PB_BATCHED's per-LOD morph arrays (PB_UNIFORM_MORPH_STARTS, PB_UNIFORM_INV_ZONES)
//   64 .. 79  the application's own fragment shader uniforms (PB_UNIFORM_APPLICATION + n)
#define PB_UNIFORM_TEXTURE_FIRST 16
#define PB_UNIFORM_APPLICATION 64
#define PB_UNIFORM_APPLICATION_END 80

#define PB_ATTRIB_FINE_POSITION_U 0
#define PB_ATTRIB_FINE_NORMAL_V 1
#define PB_ATTRIB_COARSE_POSITION_U 2
#define PB_ATTRIB_COARSE_NORMAL_V 3
#define PB_ATTRIB_PARENT_INDEX 2    // geomorph_parent_index.vert: replaces the coarse attributes
#define PB_ATTRIB_FINE_AMBIENT 4    // optional: bent normal xyz, ambient occlusion w (ClusterLod::ambient)
#define PB_ATTRIB_COARSE_AMBIENT 5  // optional: the parent's (ClusterLod::ambient_coarse)
#define PB_ATTRIB_DRAW_LOD 6        // geomorph.vert with PB_BATCHED: the draw (instanced, by base instance): PB_DRAW_ID

#define PB_STORAGE_FINE_VERTICES 0  // geomorph_parent_index.vert: all fine vertices
#define PB_STORAGE_FINE_AMBIENT 1   // geomorph_parent_index.vert: all fine vertices' ambient

#define PB_BINDING_FINE 0  // vertex buffer binding points
#define PB_BINDING_COARSE 1
#define PB_BINDING_FINE_AMBIENT 2
#define PB_BINDING_COARSE_AMBIENT 3
#define PB_BINDING_DRAW_LOD 4  // PB_BATCHED: 0, 1, 2, ... as floats, divisor 1 (the base instance as an attribute)

#define PB_UNIFORM_VIEW_PROJECTION 0
#define PB_UNIFORM_EYE 1
#define PB_UNIFORM_MORPH_START 2  // LodBands::Morph, per draw
#define PB_UNIFORM_INV_ZONE 3
#define PB_UNIFORM_LOD 4  // the buffer's LOD, per draw
#define PB_UNIFORM_LOD_COUNT 5
#define PB_UNIFORM_LIGHT_DIRECTION 6
#define PB_UNIFORM_VIEW_MODE 7
#define PB_UNIFORM_BACKFACE_PASS 8  // backfaces view: 0 draws front faces, 1 back faces
#define PB_UNIFORM_HAS_AMBIENT 9    // geomorph_parent_index.vert: 1 when the ambient storage buffer is bound
#define PB_UNIFORM_FIRST_RECORD 10  // PB_VISIBILITY: the draw's first record (pipeline/visibility_interface.h)
// geomorph.vert with PB_BATCHED: LodBands::Morph per LOD, arrays of PB_MAX_LODS
// (locations 32..47 and 48..63).
#define PB_MAX_LODS 16
// PB_BATCHED: a draw's base instance is lod + PB_MAX_LODS * layer, the layer of its
// texture in a texture array where it is textured (streaming's texture pages), else 0.
#define PB_DRAW_ID(lod, layer) ((lod) + PB_MAX_LODS * (layer))
#define PB_UNIFORM_MORPH_STARTS 32
#define PB_UNIFORM_INV_ZONES 48

// Vertex shader outputs: 0 position, 1 normal, 2 uv, 3 continuous LOD, 5 ambient
// (bent normal xyz, AO w; (0, 0, 0, 1) without an ambient stream). Location 4 is
// left to stage-specific outputs (backfaces.geom, cbh's node id); 6, with PB_BATCHED,
// is the draw's (LOD, texture layer), flat; 7, with PB_VISIBILITY, the command's
// visibility record (u_first_record + gl_DrawID), flat.
#define PB_OUT_AMBIENT 5
#define PB_OUT_DRAW 6
#define PB_OUT_RECORD 7

#define PB_MODE_LIT 0
#define PB_MODE_LOD 1

#endif
