# pb_texture: the texture half of progressive buffers.
#   pb_texture       runtime: texture-LOD blend weights, the per-cluster texture set as data
#   pb_texture_bake  straight-boundary charts, Tutte + L2 stretch minimization (Eigen),
#                    Tetris packing, baking, the CBH atlas, the .ipt texture package
#   pb_texture_gl    upload and the textured draw (two-fetch / one-fetch texture LOD)
ictinus_add_module(NAME pb_texture
  HEADERS texture_lod.hpp texture_set.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME pb_texture_bake
  HEADERS charts.hpp bake.hpp pack.hpp texture_package.hpp
  SOURCES src/charts.cpp src/stretch.cpp src/bake.cpp src/texture_package.cpp src/pack.cpp
  PUBLIC ictinus::pb_texture ictinus::pb_geometry ictinus::cbh  # chart UVs in, the CBH's coarse buffer rewritten
  PRIVATE Eigen3::Eigen
  FIND Eigen3)

ictinus_add_module(NAME pb_texture_gl
  HEADERS gl_renderer.hpp shaders/pb_texture/pbt_interface.h
  SOURCES gl/gl_renderer.cpp
  PUBLIC ictinus::pb_texture ictinus::pb_geometry_gl)
