# shlight: SH lighting from environment maps.
# Runtime (header-only, GL-free): include/ictinus/shlight/sh.hpp, envmap.hpp.
# Compiled preprocess: projection of images, sun extraction, AO / bent-normal baking (Embree 3).
ictinus_add_module(NAME shlight
  SOURCES
    src/projection.cpp
    src/bake.cpp
    src/sun.cpp
  PUBLIC
    ictinus::core
  PRIVATE
    embree
)
# GL part: SH ambient, sun, haze, cloud shadows, cross-fade (include/ictinus/shlight/gl_renderer.hpp).
ictinus_add_module(NAME shlight_gl SOURCES gl/gl_renderer.cpp PUBLIC ictinus::core ictinus::gl ictinus::shlight)
