# shadows: sun shadow maps with rotated Poisson PCF, reprojection-cache
# amortization and a selective edge blur.
#   shadows     runtime: light fitting, PCF kernels, reprojection math
#   shadows_gl  shadow map, resolve with the reprojection cache, edge blur
ictinus_add_module(NAME shadows
  HEADERS light_fit.hpp pcf.hpp reprojection.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME shadows_gl
  HEADERS gl_shadows.hpp shaders/shadows/shadows_interface.h
  SOURCES gl/gl_shadows.cpp
  PUBLIC ictinus::shadows ictinus::gl)
