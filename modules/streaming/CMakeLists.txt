# streaming: out-of-core progressive buffers.
#   streaming       runtime: residency priorities, budgets, LRU, automatic LOD control, range allocation
#   streaming_bake  the chunked .ipb container (chunks, codecs, XXH64 checksums header-only; payloads as
#                   bytes) and the loader thread
#   streaming_gl    video memory pages: buffer and texture pages that take the bytes handed to them
ictinus_add_module(NAME streaming
  HEADERS residency.hpp lod_control.hpp range_allocator.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME streaming_bake
  HEADERS package.hpp loader.hpp
  SOURCES src/package_writer.cpp src/package_reader.cpp src/loader.cpp
          src/codecs/chunk_codec.cpp src/codecs/zstd.cpp src/codecs/meshopt.cpp src/codecs/quantize.cpp
          src/codecs/texel_predict.cpp
  PUBLIC ictinus::streaming
  PRIVATE meshoptimizer::meshoptimizer zstd::libzstd_shared
  FIND meshoptimizer zstd)

ictinus_add_module(NAME streaming_gl
  HEADERS gl_pages.hpp
  SOURCES gl/gl_pages.cpp
  PUBLIC ictinus::streaming ictinus::gl)
