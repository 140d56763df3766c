ictinus_add_test(NAME pb_texture_gl
  SOURCES texture_lod_test.cpp
  LIBS ictinus::pb_texture_gl ictinus::pb_texture_bake ictinus::pb_geometry_bake ictinus::gl_capture ictinus::core_io
  LABELS gl)

ictinus_add_sample_test(NAME pb_texture_sample SAMPLE pb_texture_sample SOURCES sample_test.cpp LIBS ictinus::core ictinus::core_io)
# The CBH atlas: the coarse buffer textured from the atlas against the coarsest static buffers.
ictinus_add_test(NAME pb_texture_atlas_gl
  SOURCES coarse_atlas_test.cpp
  LIBS ictinus::pb_texture_gl ictinus::cbh_gl ictinus::pb_texture_bake ictinus::pb_geometry_bake ictinus::cbh_bake ictinus::gl_capture ictinus::core_io
  LABELS gl)
