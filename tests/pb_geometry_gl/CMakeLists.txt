ictinus_add_test(NAME pb_geometry_gl
  SOURCES geomorph_shader_test.cpp
  LIBS ictinus::pb_geometry_gl ictinus::pb_geometry_bake ictinus::core_io
  LABELS gl)

ictinus_add_sample_test(NAME pb_geometry_sample SAMPLE pb_geometry_sample SOURCES sample_test.cpp
  LIBS ictinus::core ictinus::core_io ictinus::pb_geometry_bake)
