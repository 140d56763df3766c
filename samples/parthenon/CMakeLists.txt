# parthenon_demo: every module together on the procedural Parthenon (the README's first command).
ictinus_add_sample(NAME parthenon_demo SOURCES main.cpp prepare.cpp
  LIBS ictinus::scene_bake ictinus::shlight_bake ictinus::pb_geometry_bake ictinus::pb_geometry_gl ictinus::pb_texture_bake
       ictinus::pb_texture_gl ictinus::cbh_bake ictinus::cbh_gl
       ictinus::pipeline_gl ictinus::videosky_bake ictinus::videosky_gl ictinus::shadows_gl
       ictinus::occlusion_gl ictinus::pipeline)
