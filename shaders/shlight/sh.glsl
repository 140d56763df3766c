// Cartesian evaluation of order-3 SH lighting (Sloan, "Stupid Spherical Harmonics
// (SH) Tricks", GDC 2008, appendix 10; Ramamoorthi & Hanrahan 2001, eq. 13): three
// dot products and one multiply-add per channel, the talk's "12 instructions for
// 3rd order". Mirrors ictinus::shlight::ShCartesian and sh_evaluate(ShCartesian, n)
// in include/ictinus/shlight/sh.hpp; pack with sh_cartesian() on the CPU (radiance
// for a sky colour, sh_irradiance_from_radiance() for irradiance).
#ifndef ICTINUS_SHLIGHT_SH_GLSL
#define ICTINUS_SHLIGHT_SH_GLSL

// std140: 7 vec4s, 112 bytes (static_assert'ed on the C++ side).
#include "shlight_blocks.h"  // ShCartesian

// The function the SH represents at unit direction n (irradiance or radiance,
// whichever was packed).
vec3 sh_evaluate(ShCartesian sh, vec3 n) {
  vec4 n1 = vec4(n, 1.0);
  vec4 q = n.xyzz * n.yzzx;
  vec3 result;
  result.x = dot(sh.linear[0], n1) + dot(sh.quadratic[0], q);
  result.y = dot(sh.linear[1], n1) + dot(sh.quadratic[1], q);
  result.z = dot(sh.linear[2], n1) + dot(sh.quadratic[2], q);
  return result + sh.xx_yy.xyz * (n.x * n.x - n.y * n.y);
}

#endif
