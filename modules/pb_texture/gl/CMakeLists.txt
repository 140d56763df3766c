# pb_texture_gl: upload + per-cluster textured draw (two-fetch / one-fetch texture LOD).
ictinus_add_module(NAME pb_texture_gl
  SOURCES gl_renderer.cpp
  PUBLIC ictinus::core ictinus::gl ictinus::pb_geometry_gl ictinus::pb_texture
)
