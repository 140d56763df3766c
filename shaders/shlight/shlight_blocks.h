// The std140 layouts shlight's shaders read, defined once for C++ and GLSL: the
// Cartesian SH (sh.hpp's sh_cartesian) and the lighting block of shade.frag and
// sky.frag (gl_renderer.hpp's make_lighting_block). C++ sees them in
// ictinus::shlight, checked on size and offsets; GLSL as plain structs.
#ifndef ICTINUS_SHLIGHT_BLOCKS_H
#define ICTINUS_SHLIGHT_BLOCKS_H

#ifdef __cplusplus
#include <ictinus/core/math.hpp>

#include <cstddef>

namespace ictinus::shlight {
#endif

// Per channel f(n) = dot(linear, (n, 1)) + dot(quadratic, (xy, yz, zz, zx)) + xx_yy * (x^2 - y^2).
struct ShCartesian {
  vec4 linear[3];     // per channel r, g, b: (x, y, z, constant)
  vec4 quadratic[3];  // per channel: coefficients of xy, yz, zz, zx
  vec4 xx_yy;         // rgb: coefficient of x^2 - y^2; w unused
};

// One lighting condition of the lighting block.
struct LightingBlockCondition {
  ShCartesian irradiance;  // of the sky without its sun
  ShCartesian radiance;    // the sky colour, for haze
  vec4 sun_direction;      // xyz: unit, toward the sun
  vec4 sun_irradiance;     // rgb, on a surface facing the sun
};

// The uniform block of shade.frag and sky.frag (binding SHL_BINDING_LIGHTING).
struct LightingBlock {
  LightingBlockCondition condition[2];
  vec4 albedo_exposure;  // rgb albedo, exposure
  vec4 haze;             // density, start, horizon width (radians), fade
  vec4 clouds;           // height, strength, start, unused
  vec4 detail;           // scale, strength, unused, unused
};

#ifdef __cplusplus
static_assert(sizeof(ShCartesian) == 112 && offsetof(ShCartesian, quadratic) == 48 &&
              offsetof(ShCartesian, xx_yy) == 96);
static_assert(sizeof(LightingBlockCondition) == 256 && offsetof(LightingBlockCondition, radiance) == 112 &&
              offsetof(LightingBlockCondition, sun_direction) == 224 &&
              offsetof(LightingBlockCondition, sun_irradiance) == 240);
static_assert(sizeof(LightingBlock) == 576 && offsetof(LightingBlock, albedo_exposure) == 512 &&
              offsetof(LightingBlock, haze) == 528 && offsetof(LightingBlock, clouds) == 544 &&
              offsetof(LightingBlock, detail) == 560);
}  // namespace ictinus::shlight
#endif

#endif
