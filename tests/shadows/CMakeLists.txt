ictinus_add_test(NAME shadows SOURCES shadows_test.cpp LIBS ictinus::shadows)
