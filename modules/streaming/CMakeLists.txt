# streaming: out-of-core progressive buffers.
#   streaming       runtime: residency priorities, budgets, LRU, automatic LOD control, range allocation
#   streaming_bake  the chunked .ipb package (zstd, meshoptimizer codecs, XXH64 checksums header-only) and the loader thread
ictinus_add_module(NAME streaming
  HEADERS residency.hpp lod_control.hpp range_allocator.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME streaming_bake
  HEADERS package.hpp loader.hpp
  SOURCES src/package.cpp src/loader.cpp
  PUBLIC ictinus::streaming ictinus::pb_geometry ictinus::cbh ictinus::pb_texture  # the types stored as chunks
  PRIVATE ictinus::pb_texture_bake  # the CBH atlas (pack.hpp), written as one chunk
          meshoptimizer::meshoptimizer zstd::libzstd_shared
  FIND meshoptimizer zstd)
