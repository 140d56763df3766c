// Locations shared by the occlusion module and sample (C++) and shaders/occlusion
// (GLSL): one list, so the two sides cannot drift. Plain #defines: valid in both.
#ifndef ICTINUS_OCCLUSION_INTERFACE_H
#define ICTINUS_OCCLUSION_INTERFACE_H

// probe.vert / probe.frag: a unit cube [0,1]^3 stretched over a box.
#define OCCLUSION_ATTRIB_CORNER 0
#define OCCLUSION_UNIFORM_VIEW_PROJECTION 0
#define OCCLUSION_UNIFORM_BOX_MIN 1
#define OCCLUSION_UNIFORM_BOX_MAX 2
#define OCCLUSION_UNIFORM_COLOR 3  // debug wireframe only; probes write no colour

// scene.vert / scene.frag: the sample's instanced shapes.
#define OCCLUSION_ATTRIB_POSITION 0
#define OCCLUSION_ATTRIB_NORMAL 1
#define OCCLUSION_UNIFORM_SCENE_VIEW_PROJECTION 0
#define OCCLUSION_UNIFORM_MODEL 1
#define OCCLUSION_UNIFORM_ALBEDO 2
#define OCCLUSION_UNIFORM_LIGHT_DIRECTION 3

#endif
