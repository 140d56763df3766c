# bench_streaming: per-frame CPU (LOD, priorities, cut), package bytes per triangle, prefetch memory.
ictinus_add_benchmark(bench_streaming ictinus::streaming benchmark::benchmark)
