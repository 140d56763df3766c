# pipeline: the one place that knows several modules.
#   pipeline     composition of the preprocess: pack_scene(), the whole chain of
#                pb_geometry, pb_texture, shlight, cbh and streaming, in core or out of core
#   pipeline_gl  the streamed scene renderer: residency, loader, uploads and the
#                multi-draws over pb_geometry, pb_texture and the CBH
ictinus_add_module(NAME pipeline
  HEADERS pack_scene.hpp out_of_core.hpp
  SOURCES src/pack_scene.cpp src/out_of_core.cpp
  PUBLIC ictinus::streaming_bake ictinus::pb_geometry_bake ictinus::pb_texture_bake ictinus::shlight_bake
  PRIVATE ictinus::cbh_bake ictinus::core_io)

ictinus_add_module(NAME pipeline_gl
  HEADERS gl_streamer.hpp
  SOURCES gl/gl_streamer.cpp
  PUBLIC ictinus::streaming_bake ictinus::cbh_gl ictinus::pb_texture_gl ictinus::gl)
