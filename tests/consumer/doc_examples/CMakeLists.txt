# A project outside the SDK's tree that compiles the docs' C++ examples, as a
# reader would: find_package(ictinus) with every tier (TIERS), each example in
# EXAMPLES_DIR an object of one library that links them all. No main, nothing
# linked or run: an example has to compile, as written, against the install.
# run_doc_examples.cmake extracts the examples and configures this once.
cmake_minimum_required(VERSION 3.25)
project(ictinus_doc_examples LANGUAGES CXX)
string(REPLACE "," ";" TIERS "${TIERS}")
find_package(ictinus 0.1 REQUIRED COMPONENTS ${TIERS})
file(GLOB examples ${EXAMPLES_DIR}/*.cpp)
add_library(doc_examples OBJECT ${examples})
foreach(tier IN LISTS TIERS)
  target_link_libraries(doc_examples PRIVATE ictinus::${tier})
endforeach()
