# The composition layer alone: link ictinus::pipeline, pack a mesh.
cmake_minimum_required(VERSION 3.25)
project(ictinus_pipeline_consumer LANGUAGES CXX)
find_package(ictinus 0.1 REQUIRED COMPONENTS pipeline)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ictinus::pipeline)
