# pb_geometry: progressive buffers. Preprocess (compiled: clustering, constrained
# decimation (own half-edge collapses), buffers in vertex-cache order with meshoptimizer,
# reports) plus the header-only runtime (lod.hpp, progressive_mesh.hpp). Packages: streaming.
ictinus_add_module(NAME pb_geometry
  SOURCES
    src/clustering.cpp
    src/simplify.cpp
    src/buffers.cpp
    src/build.cpp
  PUBLIC
    ictinus::core
  PRIVATE
    meshoptimizer::meshoptimizer
)
