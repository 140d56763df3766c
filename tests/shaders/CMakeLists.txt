# Every shader under shaders/ is compiled to SPIR-V (OpenGL semantics) by
# glslang, after the SDK's own #include expansion: a shader error fails CTest
# with file and line. One test per shader.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_executable(shader_check shader_check.cpp)
target_link_libraries(shader_check PRIVATE ictinus::gl)
target_compile_options(shader_check PRIVATE ${ICTINUS_WARNINGS})

set(shader_root ${PROJECT_SOURCE_DIR}/shaders)
file(GLOB_RECURSE shaders CONFIGURE_DEPENDS RELATIVE ${shader_root}
  ${shader_root}/*.vert ${shader_root}/*.frag ${shader_root}/*.comp
  ${shader_root}/*.geom ${shader_root}/*.tesc ${shader_root}/*.tese)
foreach(shader IN LISTS shaders)
  add_test(NAME shader.${shader} COMMAND shader_check ${shader_root} ${shader})
  set_tests_properties(shader.${shader} PROPERTIES LABELS unit)
endforeach()

# The check itself: a broken include must be reported at its own file and line.
add_test(NAME shader_check.reports_include_file_and_line
  COMMAND shader_check ${CMAKE_CURRENT_SOURCE_DIR}/bad broken.frag)
set_tests_properties(shader_check.reports_include_file_and_line PROPERTIES
  LABELS unit PASS_REGULAR_EXPRESSION "broken_include\\.glsl:3")
