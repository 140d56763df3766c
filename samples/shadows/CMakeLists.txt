ictinus_add_sample(NAME shadows_sample SOURCES main.cpp LIBS ictinus::shadows_gl)
