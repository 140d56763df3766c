# pb_texture: the texture half of progressive buffers. Preprocess (compiled:
# straight-boundary charts, Tutte + L2 stretch minimization, baking, texture
# package IO) plus the header-only runtime (texture_lod.hpp).
ictinus_add_module(NAME pb_texture
  SOURCES
    src/charts.cpp
    src/stretch.cpp
    src/bake.cpp
    src/texture_package.cpp
    src/pack.cpp
  PUBLIC
    ictinus::core
    ictinus::pb_geometry
  PRIVATE
    Eigen3::Eigen
)
add_subdirectory(gl)
