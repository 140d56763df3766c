ictinus_add_sample(NAME shlight_sample SOURCES main.cpp LIBS ictinus::shlight_bake ictinus::shlight_gl)
