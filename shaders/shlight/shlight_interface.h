// Locations and binding points shared by shlight_gl (C++) and shaders/shlight (GLSL).
// The lighting block's layout is LightingBlock in shlight_blocks.h, one definition
// for both languages, static_assert'ed to SHL_LIGHTING_BYTES.
#ifndef ICTINUS_SHLIGHT_INTERFACE_H
#define ICTINUS_SHLIGHT_INTERFACE_H

// Vertex attributes of the shaded mesh (ShlightVertex, 32 bytes: position.xyz + ao, bent normal.xyz + unused;
// the geometric normal in a second stream).
#define SHL_ATTRIB_POSITION_AO 0
#define SHL_ATTRIB_BENT_NORMAL 1
#define SHL_ATTRIB_NORMAL 2

// Uniform blocks.
#define SHL_BINDING_LIGHTING 0
#define SHL_BINDING_PROBE 1  // sh_probe.vert
#define SHL_LIGHTING_BYTES 576

// Textures.
#define SHL_TEXTURE_SKY 0     // the latlong HDR sky of condition A (cloud shadows, background)
#define SHL_TEXTURE_DETAIL 1  // tiling height map for the sun's bump detail
#define SHL_TEXTURE_SKY_B 2   // the latlong sky of condition B (background cross-fade)

// Uniforms.
#define SHL_UNIFORM_VIEW_PROJECTION 0
#define SHL_UNIFORM_MODEL 1
#define SHL_UNIFORM_EYE 2
#define SHL_UNIFORM_VIEW_MODE 3
#define SHL_UNIFORM_ALBEDO 4
#define SHL_UNIFORM_INV_VIEW_PROJECTION 5  // sky.frag
#define SHL_UNIFORM_EXPOSURE 6

#define SHL_VIEW_LIT 0
#define SHL_VIEW_AO 1
#define SHL_VIEW_BENT 2
#define SHL_VIEW_IRRADIANCE 3

#endif
