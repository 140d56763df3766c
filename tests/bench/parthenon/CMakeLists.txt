# parthenon_gpu_timing: the streamed renderer against brute force on one package,
# runtime tiers only (gpu_bundle.sh carries it to a GPU machine).
ictinus_add_benchmark(parthenon_gpu_timing ictinus::pipeline_gl ictinus::pb_geometry_gl
                      ictinus::scene_bake CLI11::CLI11)
