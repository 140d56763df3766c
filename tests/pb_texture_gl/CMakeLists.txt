ictinus_add_test(NAME pb_texture_gl
  SOURCES texture_lod_test.cpp
  LIBS ictinus::pb_texture_gl
  LABELS gl)

ictinus_add_sample_test(NAME pb_texture_sample SAMPLE pb_texture_sample SOURCES sample_test.cpp LIBS ictinus::core)
# The CBH atlas: the coarse buffer textured from the atlas against the coarsest static buffers.
ictinus_add_test(NAME pb_texture_atlas_gl
  SOURCES coarse_atlas_test.cpp
  LIBS ictinus::pb_texture_gl ictinus::cbh_gl
  LABELS gl)
