ictinus_add_sample_test(NAME streaming_sample SAMPLE streaming_sample SOURCES streaming_sample_test.cpp
  LIBS ictinus::streaming ictinus::pb_geometry ictinus::pb_texture)
# Textured streaming against pb_texture's renderer, residency with texels.
ictinus_add_test(NAME streaming_gl SOURCES textured_test.cpp LIBS ictinus::streaming_gl ictinus::pb_texture_gl LABELS gl)
