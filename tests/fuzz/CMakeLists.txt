# libFuzzer targets (clang only): -DICTINUS_BUILD_FUZZERS=ON with CXX=clang++.
# scripts/test.sh builds them in build/fuzz and runs each briefly.
add_executable(fuzz_package package_fuzzer.cpp)
target_compile_options(fuzz_package PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_package PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_package PRIVATE ictinus::pipeline_io)
set_target_properties(fuzz_package PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(fuzz_package_seed package_seed.cpp)
target_link_libraries(fuzz_package_seed PRIVATE ictinus::pipeline_io ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::core_io)
target_compile_definitions(fuzz_package_seed PRIVATE ICTINUS_DATA_DIR="${ICTINUS_DATA_DIR}")
set_target_properties(fuzz_package_seed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
