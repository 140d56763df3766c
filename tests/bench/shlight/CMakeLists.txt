# bench_shlight: SH projection (MP/s per layout), sun extraction, AO baking (rays/s).
ictinus_add_benchmark(bench_shlight ictinus::shlight_bake ictinus::core_io benchmark::benchmark)
