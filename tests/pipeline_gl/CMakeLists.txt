ictinus_add_sample_test(NAME streaming_sample SAMPLE streaming_sample SOURCES streaming_sample_test.cpp
  LIBS ictinus::pipeline_io ictinus::pb_geometry_bake ictinus::pb_texture_bake ictinus::cbh_bake ictinus::core_io)
ictinus_add_test(NAME pipeline_gl SOURCES textured_test.cpp
  LIBS ictinus::pipeline_gl ictinus::pb_texture_gl ictinus::pb_texture_bake ictinus::pb_geometry_bake ictinus::cbh_bake
       ictinus::gl_capture ictinus::core_io
  LABELS gl)
