// Locations shared by samples/viewer (C++) and shaders/viewer (GLSL): one list,
// so the two sides cannot drift. Plain #defines: valid in both languages.
#ifndef ICTINUS_VIEWER_INTERFACE_H
#define ICTINUS_VIEWER_INTERFACE_H

#define VIEWER_ATTRIB_POSITION 0
#define VIEWER_ATTRIB_NORMAL 1
#define VIEWER_ATTRIB_UV 2
#define VIEWER_ATTRIB_COLOR 3

#define VIEWER_UNIFORM_VIEW_PROJECTION 0
#define VIEWER_UNIFORM_LIGHT_DIRECTION 1
#define VIEWER_UNIFORM_BASE_COLOR 2
#define VIEWER_UNIFORM_HAS_TEXTURE 3
#define VIEWER_UNIFORM_VIEW_MODE 4
#define VIEWER_UNIFORM_EYE 5
#define VIEWER_UNIFORM_BACKFACE_PASS 6  // backfaces view: 0 draws front faces, 1 back faces

#define VIEWER_UNIFORM_BASE_COLOR_TEXTURE 7

#define VIEWER_TEXTURE_BASE_COLOR 0  // texture unit

// VIEWER_UNIFORM_VIEW_MODE values.
#define VIEWER_MODE_LIT 0
#define VIEWER_MODE_NORMALS 1

#endif
