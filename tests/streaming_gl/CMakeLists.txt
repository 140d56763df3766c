ictinus_add_sample_test(NAME streaming_sample SAMPLE streaming_sample SOURCES streaming_sample_test.cpp
  LIBS ictinus::streaming ictinus::pb_geometry)
