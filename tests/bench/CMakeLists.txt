# Google Benchmark and scripted side-by-side comparisons: speed and memory
# figures come from here, never from unit tests.
find_package(benchmark REQUIRED)

function(ictinus_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${ICTINUS_WARNINGS})
  target_compile_definitions(${name} PRIVATE ICTINUS_DATA_DIR="${ICTINUS_DATA_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

ictinus_add_benchmark(bench_core ictinus::core ictinus::core_io benchmark::benchmark_main)
# pb_vs_full.sh: viewer vs pb_geometry_sample along one path.
ictinus_add_benchmark(compare_runs ictinus::core ictinus::core_io nlohmann_json::nlohmann_json)
# bench_pb_geometry: progressive-buffer preprocess vs meshopt_simplify.
ictinus_add_benchmark(bench_pb_geometry ictinus::pb_geometry_bake ictinus::core_io meshoptimizer::meshoptimizer benchmark::benchmark)
ictinus_add_benchmark(occlusion_walk_summary ictinus::core ictinus::core_io nlohmann_json::nlohmann_json)  # occlusion_walk.sh: culled vs not along the walk

# Per-module benchmarks, each in its own folder.
add_subdirectory(pb_texture)
add_subdirectory(cbh)
add_subdirectory(streaming)
add_subdirectory(scene)
add_subdirectory(shlight)
add_subdirectory(videosky)
add_subdirectory(shadows)
add_subdirectory(parthenon)
# parthenon/parthenon_vs_brute_force.sh: the demo against its baseline (uses compare_runs and parthenon_demo).
# parthenon/occlusion_flythrough.sh: its occlusion culling against none (the same two).
