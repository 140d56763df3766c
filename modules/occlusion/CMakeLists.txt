# occlusion: per-cluster occlusion-query culling with probe boxes.
#   occlusion     runtime: the visibility state machine
#   occlusion_gl  queries, probe boxes, polling
ictinus_add_module(NAME occlusion
  HEADERS visibility.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME occlusion_gl
  HEADERS gl_culler.hpp shaders/occlusion/occlusion_interface.h
  SOURCES gl/gl_culler.cpp
  PUBLIC ictinus::occlusion ictinus::gl)
