# bench_scene: procedural Parthenon generation (time, peak memory) and the
# pb_geometry preprocess of the generated scene.
ictinus_add_benchmark(bench_scene ictinus::scene_bake ictinus::pb_geometry_bake)
