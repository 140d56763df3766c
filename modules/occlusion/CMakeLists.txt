# occlusion: per-cluster occlusion-query culling with probe boxes.
#   occlusion     runtime: the visibility state machine; two-pass culling's bookkeeping and
#                 the depth pyramid's CPU reference
#   occlusion_gl  queries, probe boxes, polling; the depth pyramid in compute shaders, two-pass culling
ictinus_add_module(NAME occlusion
  HEADERS visibility.hpp depth_pyramid.hpp two_pass.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME occlusion_gl
  HEADERS gl_culler.hpp gl_depth_pyramid.hpp gl_two_pass.hpp shaders/occlusion/occlusion_interface.h
  SOURCES gl/gl_culler.cpp gl/gl_depth_pyramid.cpp
  PUBLIC ictinus::occlusion ictinus::gl)
