ictinus_add_test(NAME cbh_gl SOURCES cbh_renderer_test.cpp LIBS ictinus::cbh_gl ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::gl_capture ictinus::core_io LABELS gl)
ictinus_add_sample_test(NAME cbh_sample SAMPLE cbh_sample SOURCES cbh_sample_test.cpp LIBS ictinus::core ictinus::core_io)
