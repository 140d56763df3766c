// Locations shared by pb_texture_gl (C++) and shaders/pb_texture (GLSL), on top
// of shaders/pb_geometry/pb_interface.h (whose vertex shaders pb_texture reuses).
#ifndef ICTINUS_PBT_INTERFACE_H
#define ICTINUS_PBT_INTERFACE_H

#define PBT_SAMPLER_ALBEDO 0  // texture units
#define PBT_SAMPLER_NORMAL 1
#define PBT_SAMPLER_OCCLUSION 2  // half-resolution AO (R8; a 1x1 white texture where none was baked)

#define PBT_UNIFORM_BLEND 16  // PBT_BLEND_*
#define PBT_UNIFORM_VIEW 17   // PBT_VIEW_*
#define PBT_UNIFORM_NORMAL_MAP 18  // 1: shade with the baked normal map
#define PBT_UNIFORM_CHART_COLOR 19  // per draw: the cluster's debug colour
#define PBT_UNIFORM_STRETCH 20      // per draw: the chart's L2 stretch
#define PBT_UNIFORM_TEXTURE_SIZE 21 // per draw: the cluster's LOD 0 texture side
#define PBT_UNIFORM_OCCLUSION 22    // 1: multiply the ambient term by the AO texture

#define PBT_BLEND_TWO_FETCH 0  // mix(level lod, level lod + 1, t): the talk
#define PBT_BLEND_ONE_FETCH 1  // textureLod(lod + t): the talk's "possible improvement"
#define PBT_BLEND_HARDWARE 2   // texture(): GL's own mip selection (reference renders)

#define PBT_VIEW_TEXTURED 0
#define PBT_VIEW_CHARTS 1
#define PBT_VIEW_STRETCH 2
#define PBT_VIEW_TEXEL_DENSITY 3
#define PBT_VIEW_ALBEDO 4  // the fetched albedo, unlit, written as-is (tests)
#define PBT_VIEW_OCCLUSION 5  // the fetched AO as grey, unlit, written as-is

#endif
