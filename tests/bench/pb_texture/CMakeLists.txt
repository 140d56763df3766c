# bench_pb_texture: parametrization (charts + Tutte + stretch), stretch passes alone, baking: seconds per million triangles.
ictinus_add_benchmark(bench_pb_texture ictinus::pb_texture_bake ictinus::pb_geometry_bake ictinus::core_io benchmark::benchmark)
