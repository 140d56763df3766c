// Locations shared by samples/parthenon (C++) and shaders/parthenon (GLSL): one
// list, so the two sides cannot drift. Plain #defines: valid in both.
#ifndef ICTINUS_PARTHENON_INTERFACE_H
#define ICTINUS_PARTHENON_INTERFACE_H

// gbuffer.frag outputs (the progressive buffers', the coarse buffer's and the
// brute-force baseline's fragment shader).
#define PARTHENON_OUT_ALBEDO 0  // RGBA8: linear albedo, 1 (the temple) or 0 (a statue)
#define PARTHENON_OUT_NORMAL 1  // RGBA8: world normal * 0.5 + 0.5 (what shadows::resolve reads), 1
#define PARTHENON_OUT_BENT 2    // RGBA8: bent normal * 0.5 + 0.5, ambient occlusion

// gbuffer.frag's material (set once per program): the first of the application's
// locations in the progressive-buffer family (pb_interface.h's registry,
// PB_UNIFORM_APPLICATION + 0; static_assert'ed in samples/parthenon/renderers.hpp).
#define PARTHENON_UNIFORM_MATERIAL 64
#define PARTHENON_MATERIAL_TEMPLE 0
#define PARTHENON_MATERIAL_STATUE 1

// composite.frag: texture units (0 and 1 are the video sky's) and uniforms.
#define PARTHENON_UNIT_DEPTH 2
#define PARTHENON_UNIT_ALBEDO 3
#define PARTHENON_UNIT_NORMAL 4
#define PARTHENON_UNIT_BENT 5
#define PARTHENON_UNIT_SHADOW 6
#define PARTHENON_BLOCK_LIGHTING 2  // std140 CompositeBlock (below)

#define PARTHENON_UNIFORM_INVERSE_VIEW_PROJECTION 0
#define PARTHENON_UNIFORM_EYE 1
#define PARTHENON_UNIFORM_MODE 2

// composite modes
#define PARTHENON_MODE_LIT 0
#define PARTHENON_MODE_ALBEDO 1  // the LOD colour view writes its colours as albedo: shown unlit
#define PARTHENON_MODE_AO 2
#define PARTHENON_MODE_SHADOW 3

// The lighting pass's uniform block (composite.frag), defined once for C++
// (ictinus::parthenon::CompositeBlock, checked on size and offsets) and GLSL.
#ifdef __cplusplus
#include <ictinus/shlight/shlight_blocks.h>

#include <cstddef>

namespace ictinus::parthenon {
using shlight::ShCartesian;
#else
#include "shlight/shlight_blocks.h"
#endif

struct CompositeBlock {
  ShCartesian irradiance;         // of the sky without its sun
  ShCartesian radiance;           // the sky's radiance (haze colour)
  vec4 to_sun;                    // xyz unit
  vec4 sun_irradiance;            // rgb, on a surface facing the sun
  vec4 switches;                  // exposure, ambient occlusion on, shadows on, cloud shadows on
  vec4 haze;                      // density (1/m), start (m), cloud layer height (m), cloud strength
  ShCartesian museum_irradiance;  // the statues' other lighting condition
  vec4 museum_to_light;           // xyz unit
  vec4 museum_light;              // rgb irradiance of the museum's brightest light
  vec4 statues;                   // x: the cross-fade, 0 museum .. 1 pediment
  vec4 plain;                     // rgb albedo of the land around the rock, w its height (above every eye: none)
};

#ifdef __cplusplus
static_assert(sizeof(CompositeBlock) == 3 * 112 + 8 * 16 && offsetof(CompositeBlock, to_sun) == 224 &&
              offsetof(CompositeBlock, museum_irradiance) == 288 && offsetof(CompositeBlock, museum_to_light) == 400 &&
              offsetof(CompositeBlock, plain) == 448);
}  // namespace ictinus::parthenon
#endif

#endif
