# ictinus-scene: the procedural Parthenon, the demo's default scene (scene).
add_executable(ictinus-scene main.cpp)
target_link_libraries(ictinus-scene PRIVATE ictinus::scene_bake ictinus::core_io ictinus_cli nlohmann_json::nlohmann_json)
target_compile_options(ictinus-scene PRIVATE ${ICTINUS_WARNINGS})
set_target_properties(ictinus-scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS ictinus-scene RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
