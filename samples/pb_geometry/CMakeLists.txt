ictinus_add_sample(NAME pb_geometry_sample SOURCES main.cpp LIBS ictinus::pb_geometry_bake ictinus::pb_geometry_gl ictinus::pipeline_io)
