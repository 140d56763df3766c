# shadows: sun shadow maps with rotated Poisson PCF, reprojection-cache
# amortization and a selective edge blur.
# Runtime (header-only, GL-free): include/ictinus/shadows/{light_fit,pcf,reprojection}.hpp.
ictinus_add_module(NAME shadows PUBLIC ictinus::core)
# GL part: shadow map, resolve with the reprojection cache, edge blur
# (include/ictinus/shadows/gl_shadows.hpp).
ictinus_add_module(NAME shadows_gl SOURCES gl/gl_shadows.cpp PUBLIC ictinus::core ictinus::gl ictinus::shadows)
