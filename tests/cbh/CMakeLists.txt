ictinus_add_test(NAME cbh SOURCES hierarchy_test.cpp LIBS ictinus::cbh)
