# occlusion: per-cluster occlusion-query culling with probe boxes.
# Runtime (header-only, GL-free): include/ictinus/occlusion/visibility.hpp.
ictinus_add_module(NAME occlusion PUBLIC ictinus::core)
# GL part: queries, probe boxes, polling (include/ictinus/occlusion/gl_culler.hpp).
ictinus_add_module(NAME occlusion_gl SOURCES gl/gl_culler.cpp PUBLIC ictinus::core ictinus::gl ictinus::occlusion)
