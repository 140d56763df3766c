# bench_videosky: encode throughput, the generated day's compression at 1024^2,
# decode + upload at 1024^2.
ictinus_add_benchmark(bench_videosky ictinus::videosky_gl ictinus::videosky_bake benchmark::benchmark)
