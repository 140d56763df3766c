// Locations shared by samples/parthenon (C++) and shaders/parthenon (GLSL): one
// list, so the two sides cannot drift. Plain #defines: valid in both.
#ifndef ICTINUS_PARTHENON_INTERFACE_H
#define ICTINUS_PARTHENON_INTERFACE_H

// gbuffer.frag outputs (the progressive buffers', the coarse buffer's and the
// brute-force baseline's fragment shader).
#define PARTHENON_OUT_ALBEDO 0  // RGBA8: linear albedo, 1 (the temple) or 0 (a statue)
#define PARTHENON_OUT_NORMAL 1  // RGBA8: world normal * 0.5 + 0.5 (what shadows::resolve reads), 1
#define PARTHENON_OUT_BENT 2    // RGBA8: bent normal * 0.5 + 0.5, ambient occlusion

// gbuffer.frag's material (set once per program; past the pb/cbh uniform locations).
#define PARTHENON_UNIFORM_MATERIAL 20
#define PARTHENON_MATERIAL_TEMPLE 0
#define PARTHENON_MATERIAL_STATUE 1

// composite.frag: texture units (0 and 1 are the video sky's) and uniforms.
#define PARTHENON_UNIT_DEPTH 2
#define PARTHENON_UNIT_ALBEDO 3
#define PARTHENON_UNIT_NORMAL 4
#define PARTHENON_UNIT_BENT 5
#define PARTHENON_UNIT_SHADOW 6
#define PARTHENON_BLOCK_LIGHTING 2  // std140 CompositeBlock (main.cpp's CompositeBlock)

#define PARTHENON_UNIFORM_INVERSE_VIEW_PROJECTION 0
#define PARTHENON_UNIFORM_EYE 1
#define PARTHENON_UNIFORM_MODE 2

// composite modes
#define PARTHENON_MODE_LIT 0
#define PARTHENON_MODE_ALBEDO 1  // the LOD colour view writes its colours as albedo: shown unlit
#define PARTHENON_MODE_AO 2
#define PARTHENON_MODE_SHADOW 3

#endif
