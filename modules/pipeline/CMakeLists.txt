# pipeline: the one place that knows several modules.
#   pipeline_io  the typed package layer: pb_geometry clusters, the cbh hierarchy and
#                pb_texture textures as streaming_bake's chunks (package_io.hpp); runtime types only
#   pipeline     composition of the preprocess: pack_scene(), the whole chain of
#                pb_geometry, pb_texture, shlight, cbh and streaming, in core or out of core
#   pipeline_gl  the streamed scene renderer: residency, loader, streaming_gl's pages and the
#                multi-draws over pb_geometry, pb_texture and the CBH
ictinus_add_module(NAME pipeline_io
  HEADERS package_io.hpp
  SOURCES src/package_io.cpp
  PUBLIC ictinus::streaming_bake ictinus::pb_geometry ictinus::cbh ictinus::pb_texture)

ictinus_add_module(NAME pipeline
  HEADERS pack_scene.hpp out_of_core.hpp
  SOURCES src/pack_scene.cpp src/out_of_core.cpp
  PUBLIC ictinus::pipeline_io ictinus::pb_geometry_bake ictinus::pb_texture_bake ictinus::shlight_bake
  PRIVATE ictinus::cbh_bake ictinus::core_io nlohmann_json::nlohmann_json
  FIND nlohmann_json)

ictinus_add_module(NAME pipeline_gl
  HEADERS gl_streamer.hpp shaders/pipeline/visibility_interface.h
  SOURCES gl/gl_streamer.cpp
  PUBLIC ictinus::pipeline_io ictinus::streaming_gl ictinus::cbh_gl ictinus::pb_texture_gl ictinus::gl
  PRIVATE ictinus::occlusion)
