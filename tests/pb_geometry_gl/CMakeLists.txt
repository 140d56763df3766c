ictinus_add_test(NAME pb_geometry_gl
  SOURCES geomorph_shader_test.cpp
  LIBS ictinus::pb_geometry_gl
  LABELS gl)

if(TARGET pb_geometry_sample)
  ictinus_add_test(NAME pb_geometry_sample
    SOURCES sample_test.cpp
    LIBS ictinus::core nlohmann_json::nlohmann_json
    LABELS gl)
  target_compile_definitions(test_pb_geometry_sample PRIVATE PB_GEOMETRY_SAMPLE_EXE="$<TARGET_FILE:pb_geometry_sample>")
  add_dependencies(test_pb_geometry_sample pb_geometry_sample)
endif()
