# parthenon_demo: every module together on the procedural Parthenon (the README's first command).
ictinus_add_sample(NAME parthenon_demo SOURCES main.cpp prepare.cpp
  LIBS ictinus::scene ictinus::shlight ictinus::pb_geometry ictinus::pb_geometry_gl ictinus::pb_texture
       ictinus::pb_texture_gl ictinus::cbh ictinus::cbh_gl
       ictinus::streaming ictinus::streaming_gl ictinus::videosky ictinus::videosky_gl ictinus::shadows_gl
       ictinus::occlusion_gl)
