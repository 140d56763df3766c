# Command-line preprocessors: thin mains over module APIs.

# ictinus-pack: mesh -> progressive-buffer package (pb_geometry).
add_executable(ictinus-pack ictinus-pack/main.cpp ictinus-pack/slurm.cpp)
target_link_libraries(ictinus-pack PRIVATE ictinus::pipeline ictinus::pb_texture_bake ictinus::shlight_bake ictinus_cli nlohmann_json::nlohmann_json)
target_compile_options(ictinus-pack PRIVATE ${ICTINUS_WARNINGS})
set_target_properties(ictinus-pack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS ictinus-pack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# ictinus-sh: SH projection and irradiance of environment maps (shlight).
add_subdirectory(ictinus-sh)

# ictinus-sky: HDR sky time-lapse -> video sky (videosky).
add_subdirectory(ictinus-sky)

# ictinus-inspect: table of contents and --verify of a package (streaming).
add_subdirectory(ictinus-inspect)

# ictinus-scene: the procedural Parthenon, the demo's default scene.
add_subdirectory(ictinus-scene)
