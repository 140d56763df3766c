# A project outside the SDK's tree that takes one tier and nothing else, as an
# engine would: find_package(ictinus COMPONENTS <tier>), link ictinus::<tier>,
# include one of its headers. run_consumer.cmake configures it once per tier and
# reads what it found and what it links.
cmake_minimum_required(VERSION 3.25)
project(ictinus_tier_consumer LANGUAGES CXX)
find_package(ictinus 0.1 REQUIRED COMPONENTS ${TIER})
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ictinus::${TIER})
target_compile_definitions(consumer PRIVATE TIER_HEADER=<${HEADER}>)
