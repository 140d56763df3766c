# cbh: the coarse buffer hierarchy.
#   cbh       runtime: the tree, the per-frame cut, the coarse buffer as data
#   cbh_bake  the greedy bottom-up tree and the one coarse buffer
#   cbh_gl    one coarse buffer, one draw per cut range or one multi-draw-indirect
ictinus_add_module(NAME cbh
  HEADERS hierarchy.hpp coarse_buffer.hpp
  PUBLIC ictinus::core ictinus::pb_geometry)

ictinus_add_module(NAME cbh_bake
  HEADERS build.hpp
  SOURCES src/build.cpp
  PUBLIC ictinus::cbh)

ictinus_add_module(NAME cbh_gl
  HEADERS gl_renderer.hpp shaders/cbh/cbh_interface.h
  SOURCES gl/gl_renderer.cpp
  PUBLIC ictinus::cbh ictinus::pb_geometry_gl)
