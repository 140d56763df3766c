# ictinus-sh: SH projection and irradiance of environment maps (shlight).
add_executable(ictinus-sh main.cpp)
target_link_libraries(ictinus-sh PRIVATE ictinus::shlight_bake ictinus::core_io ictinus_cli nlohmann_json::nlohmann_json)
target_compile_options(ictinus-sh PRIVATE ${ICTINUS_WARNINGS})
set_target_properties(ictinus-sh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS ictinus-sh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
