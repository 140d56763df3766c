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

// pyramid.comp: one level of the depth pyramid (include/ictinus/occlusion/depth_pyramid.hpp).
#define OCCLUSION_PYRAMID_GROUP 8               // work group side, texels
#define OCCLUSION_UNIT_PYRAMID_SOURCE 0         // the depth texture (level 0) or the pyramid (above)
#define OCCLUSION_IMAGE_PYRAMID_TARGET 0        // r32f: the level written
#define OCCLUSION_UNIFORM_PYRAMID_SOURCE_LEVEL 0  // the level read; -1: level 0 from the depth texture

// cull_boxes.comp: boxes against the pyramid.
#define OCCLUSION_CULL_GROUP 64
#define OCCLUSION_BUFFER_BOXES 0    // vec4 min, vec4 max per box (w unused)
#define OCCLUSION_BUFFER_VISIBLE 1  // uint per box: 1 may be visible, 0 hidden
#define OCCLUSION_UNIT_PYRAMID 0
#define OCCLUSION_CULL_SPAN 4  // a box is tested at the level where it spans at most this many texels
#define OCCLUSION_UNIFORM_CULL_VIEW_PROJECTION 0
#define OCCLUSION_UNIFORM_CULL_COUNT 1
#define OCCLUSION_UNIFORM_CULL_SIZE 2  // ivec2: level 0's size
#define OCCLUSION_UNIFORM_CULL_LEVELS 3

#endif
