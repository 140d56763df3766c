# GL tests render headless (EGL; llvmpipe on machines without a GPU) and assert on pixels.
ictinus_add_test(NAME gl
  SOURCES gl_test.cpp
  LIBS ictinus::gl ictinus::gl_capture ictinus::core_io opencv_core opencv_videoio
  LABELS gl)

ictinus_add_sample_test(NAME viewer SAMPLE viewer SOURCES viewer_test.cpp LIBS ictinus::core ictinus::core_io)
