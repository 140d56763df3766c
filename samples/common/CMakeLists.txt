# The shallow framework every sample links: options, frame loop, camera path,
# capture, stats, HUD. Not part of the SDK's installed API.
pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)

add_library(ictinus_sample_common STATIC app.cpp camera_path.cpp)
target_include_directories(ictinus_sample_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ictinus_sample_common PRIVATE ${ICTINUS_WARNINGS})
target_link_libraries(ictinus_sample_common
  PUBLIC ictinus::core ictinus::core_io ictinus::gl ictinus::gl_capture ictinus_cli nlohmann_json::nlohmann_json
  PUBLIC PkgConfig::imgui
  PRIVATE glfw)
