ictinus_add_test(NAME videosky_gl
  SOURCES
    gl_player_test.cpp
  LIBS
    ictinus::videosky_gl ictinus::videosky_bake ictinus::core_io
  LABELS gl)

ictinus_add_sample_test(NAME videosky_sample SAMPLE videosky_sample SOURCES sample_test.cpp LIBS ictinus::core ictinus::core_io)

# ictinus-sky end to end: a CPU tool, so labelled unit.
if(TARGET ictinus-sky)
  ictinus_add_test(NAME ictinus_sky SOURCES cli_test.cpp LIBS ictinus::core ictinus::core_io nlohmann_json::nlohmann_json LABELS unit)
  target_compile_definitions(test_ictinus_sky PRIVATE ICTINUS_SKY_EXE="$<TARGET_FILE:ictinus-sky>")
  add_dependencies(test_ictinus_sky ictinus-sky)
endif()
