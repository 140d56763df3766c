# GL tests render headless (EGL; llvmpipe on machines without a GPU) and assert on pixels.
ictinus_add_test(NAME gl
  SOURCES gl_test.cpp
  LIBS ictinus::gl opencv_core opencv_videoio
  LABELS gl)

if(TARGET viewer)
  ictinus_add_test(NAME viewer
    SOURCES viewer_test.cpp
    LIBS ictinus::core nlohmann_json::nlohmann_json
    LABELS gl)
  target_compile_definitions(test_viewer PRIVATE VIEWER_EXE="$<TARGET_FILE:viewer>")
  add_dependencies(test_viewer viewer)
endif()
