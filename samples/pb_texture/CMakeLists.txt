ictinus_add_sample(NAME pb_texture_sample SOURCES main.cpp LIBS ictinus::pipeline ictinus::pb_texture_gl)
