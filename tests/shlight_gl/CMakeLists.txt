ictinus_add_test(NAME shlight_gl
  SOURCES
    sh_shader_test.cpp
    renderer_test.cpp
  LIBS
    ictinus::shlight_bake ictinus::shlight_gl ictinus::gl ictinus::gl_capture ictinus::core_io
  LABELS gl)

ictinus_add_sample_test(NAME shlight_sample SAMPLE shlight_sample SOURCES sample_test.cpp LIBS ictinus::core ictinus::core_io)

# ictinus-sh end to end: a CPU tool, so labelled unit.
if(TARGET ictinus-sh)
  ictinus_add_test(NAME ictinus_sh SOURCES cli_test.cpp LIBS ictinus::core ictinus::core_io nlohmann_json::nlohmann_json LABELS unit)
  target_compile_definitions(test_ictinus_sh PRIVATE ICTINUS_SH_EXE="$<TARGET_FILE:ictinus-sh>")
  add_dependencies(test_ictinus_sh ictinus-sh)
endif()
