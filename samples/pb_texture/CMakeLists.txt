ictinus_add_sample(NAME pb_texture_sample SOURCES main.cpp LIBS ictinus::pb_texture ictinus::pb_texture_gl ictinus::streaming ictinus::shlight)
