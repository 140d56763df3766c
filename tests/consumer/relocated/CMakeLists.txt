# Built against an install prefix that was moved after installing, then copied into
# its bin/: prints where gl::default_shader_dirs() looks, and the folder the
# package config exports, for run_consumer.cmake to compare with the moved prefix.
cmake_minimum_required(VERSION 3.25)
project(ictinus_relocated_consumer LANGUAGES CXX)
find_package(ictinus 0.1 REQUIRED COMPONENTS gl)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ictinus::gl)
target_compile_definitions(consumer PRIVATE EXPORTED_SHADER_DIR="${ictinus_SHADER_DIR}")
