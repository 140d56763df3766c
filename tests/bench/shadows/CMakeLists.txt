# bench_shadows: GPU time of the shadow resolve, amortized 4-tap vs 1/4/16-tap.
ictinus_add_benchmark(bench_shadows ictinus::shadows_gl benchmark::benchmark)
target_include_directories(bench_shadows PRIVATE ${PROJECT_SOURCE_DIR}/samples/common)
