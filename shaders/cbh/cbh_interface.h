// Locations shared by cbh_gl (C++) and shaders/cbh (GLSL). Vertices are
// pb_geometry's PbVertex (two vec4s: position.xyz + u, normal.xyz + v).
//
// The coarse buffer is drawn with the same fragment shaders as the progressive
// buffers (pb_geometry's, or an application's that follows pb_interface.h), so
// the uniforms both stages share have pb_geometry's locations and coarse.vert
// writes geomorph.vert's outputs (static_assert'ed in modules/cbh/gl).
#ifndef ICTINUS_CBH_INTERFACE_H
#define ICTINUS_CBH_INTERFACE_H

#define CBH_ATTRIB_POSITION_U 0
#define CBH_ATTRIB_NORMAL_V 1
#define CBH_ATTRIB_NODE 2  // per instance: the node id, fetched through the draw's base instance
#define CBH_ATTRIB_AMBIENT 3  // optional: bent normal xyz, AO w (CoarseBuffer::ambient)

#define CBH_BINDING_VERTICES 0
#define CBH_BINDING_NODES 1
#define CBH_BINDING_AMBIENT 2

#define CBH_UNIFORM_VIEW_PROJECTION 0  // PB_UNIFORM_VIEW_PROJECTION
#define CBH_UNIFORM_LOD_COUNT 5        // PB_UNIFORM_LOD_COUNT
#define CBH_UNIFORM_LIGHT_DIRECTION 6  // PB_UNIFORM_LIGHT_DIRECTION
#define CBH_UNIFORM_VIEW_MODE 7        // PB_UNIFORM_VIEW_MODE
#define CBH_UNIFORM_FIRST_RECORD 10    // PB_UNIFORM_FIRST_RECORD (PB_VISIBILITY)
#define CBH_OUT_RECORD 7               // PB_OUT_RECORD (PB_VISIBILITY)

#define CBH_MODE_LIT 0    // PB_MODE_LIT
#define CBH_MODE_LOD 1    // PB_MODE_LOD: the coarsest LOD's colour
#define CBH_MODE_NODES 2  // each draw in the colour of its first node

#endif
