# bench_pb_texture: parametrization (charts + Tutte + stretch), stretch passes alone, baking: seconds per million triangles.
ictinus_add_benchmark(bench_pb_texture ictinus::pb_texture benchmark::benchmark)
