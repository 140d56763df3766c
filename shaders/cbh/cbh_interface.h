// Locations shared by cbh_gl (C++) and shaders/cbh (GLSL). Vertices are
// pb_geometry's PbVertex (two vec4s: position.xyz + u, normal.xyz + v).
#ifndef ICTINUS_CBH_INTERFACE_H
#define ICTINUS_CBH_INTERFACE_H

#define CBH_ATTRIB_POSITION_U 0
#define CBH_ATTRIB_NORMAL_V 1
#define CBH_ATTRIB_NODE 2  // per instance: the node id, fetched through the draw's base instance

#define CBH_BINDING_VERTICES 0
#define CBH_BINDING_NODES 1

#define CBH_UNIFORM_VIEW_PROJECTION 0
#define CBH_UNIFORM_LIGHT_DIRECTION 1
#define CBH_UNIFORM_VIEW_MODE 2

#define CBH_MODE_LIT 0
#define CBH_MODE_NODES 1  // each draw in the colour of its first node

#endif
