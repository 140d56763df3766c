# streaming: out-of-core progressive buffers. Compiled: the chunked package
# (zstd, meshoptimizer codecs, xxHash) and the loader thread. Runtime
# (header-only): residency priorities, budgets, LRU, automatic LOD control.
ictinus_add_module(NAME streaming
  SOURCES
    src/package.cpp
    src/loader.cpp
    src/out_of_core.cpp
  PUBLIC
    ictinus::core ictinus::pb_geometry ictinus::cbh
    ictinus::pb_texture  # TextureSet: the per-cluster textures stored as texture chunks
  PRIVATE
    meshoptimizer::meshoptimizer zstd::libzstd_shared PkgConfig::xxhash
)
# GL part: uploads within the per-frame budget, the never-a-hole draw (include/ictinus/streaming/gl_streamer.hpp).
ictinus_add_module(NAME streaming_gl SOURCES gl/gl_streamer.cpp PUBLIC ictinus::streaming ictinus::cbh_gl ictinus::gl)
