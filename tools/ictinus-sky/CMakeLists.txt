# ictinus-sky: HDR sky time-lapse -> video sky, and its CPU reference decoder (videosky).
add_executable(ictinus-sky main.cpp)
target_link_libraries(ictinus-sky PRIVATE ictinus::videosky_bake ictinus::core_io ictinus_cli nlohmann_json::nlohmann_json)
target_compile_options(ictinus-sky PRIVATE ${ICTINUS_WARNINGS})
set_target_properties(ictinus-sky PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS ictinus-sky RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
