# pb_geometry_gl: upload + per-frame LOD selection + geomorph draw.
ictinus_add_module(NAME pb_geometry_gl
  SOURCES gl_renderer.cpp
  PUBLIC ictinus::core ictinus::gl
)
