# pb_geometry: progressive buffers. Preprocess (compiled: clustering, constrained
# decimation (own half-edge collapses), buffers in vertex-cache order with meshoptimizer,
# package IO) plus the header-only runtime (lod.hpp, progressive_mesh.hpp).
ictinus_add_module(NAME pb_geometry
  SOURCES
    src/clustering.cpp
    src/simplify.cpp
    src/buffers.cpp
    src/build.cpp
    src/package.cpp
  PUBLIC
    ictinus::core
  PRIVATE
    meshoptimizer::meshoptimizer
)
