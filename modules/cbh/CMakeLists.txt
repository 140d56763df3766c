# cbh: the coarse buffer hierarchy. Preprocess (compiled): the greedy bottom-up
# tree and the one coarse buffer (src/build.cpp). Runtime (header-only): the
# per-frame cut (include/ictinus/cbh/hierarchy.hpp).
ictinus_add_module(NAME cbh SOURCES src/build.cpp PUBLIC ictinus::core ictinus::pb_geometry)
# GL part: one coarse buffer, one draw per cut range or one multi-draw-indirect.
ictinus_add_module(NAME cbh_gl SOURCES gl/gl_renderer.cpp PUBLIC ictinus::core ictinus::gl ictinus::cbh)
