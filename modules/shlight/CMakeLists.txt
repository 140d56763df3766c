# shlight: SH lighting from environment maps.
#   shlight       runtime: SH9, irradiance, Cartesian evaluation, environment maps, the sun and AO as data
#   shlight_bake  SH projection of images, sun extraction, AO / bent-normal baking (Embree 3)
#   shlight_gl    SH ambient, sun, haze, cloud shadows, cross-fade
ictinus_add_module(NAME shlight
  HEADERS sh.hpp envmap.hpp lighting.hpp shaders/shlight/shlight_blocks.h
  PUBLIC ictinus::core)

ictinus_add_module(NAME shlight_bake
  HEADERS projection.hpp sun.hpp bake.hpp
  SOURCES src/projection.cpp src/bake.cpp src/sun.cpp
  PUBLIC ictinus::shlight
  PRIVATE embree
  FIND embree)

ictinus_add_module(NAME shlight_gl
  HEADERS gl_renderer.hpp shaders/shlight/shlight_interface.h
  SOURCES gl/gl_renderer.cpp
  PUBLIC ictinus::shlight ictinus::gl)
