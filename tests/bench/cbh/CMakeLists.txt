# bench_cbh: tree build time (10k, 100k clusters), cut cost, draw calls along a receding camera.
ictinus_add_benchmark(bench_cbh ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::core_io benchmark::benchmark)
