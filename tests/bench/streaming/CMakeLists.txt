# bench_streaming: per-frame CPU (LOD, priorities, cut), package bytes per triangle, prefetch memory.
ictinus_add_benchmark(bench_streaming ictinus::pipeline_io ictinus::pb_geometry_bake ictinus::cbh_bake ictinus::core_io benchmark::benchmark)
# out_of_core_peak.sh: ictinus-pack in core vs --max-memory on the procedural Parthenon (time, peak memory).
# bench_streaming_textures: texture chunks, bytes per texel per codec, decode speed.
ictinus_add_benchmark(bench_streaming_textures ictinus::pipeline_io ictinus::pb_texture_bake ictinus::pb_geometry_bake ictinus::cbh_bake ictinus::core_io benchmark::benchmark)
# bench_draw_calls: what a draw call costs by how it is issued (separate, base instance, multi-draw indirect, probes).
ictinus_add_benchmark(bench_draw_calls ictinus::pipeline_gl ictinus::gl benchmark::benchmark)
