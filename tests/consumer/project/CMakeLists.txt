# A project outside the SDK's tree, as a user would write it.
cmake_minimum_required(VERSION 3.25)
project(ictinus_consumer LANGUAGES CXX)
find_package(ictinus 0.1 REQUIRED COMPONENTS core gl pb_geometry pb_geometry_gl cbh cbh_gl streaming streaming_gl
  shlight shlight_gl shadows shadows_gl)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ictinus::core ictinus::gl ictinus::pb_geometry ictinus::pb_geometry_gl
  ictinus::cbh_gl ictinus::streaming_gl ictinus::shlight_gl ictinus::shadows_gl)
target_compile_definitions(consumer PRIVATE SHADER_DIR="${ictinus_SHADER_DIR}")
