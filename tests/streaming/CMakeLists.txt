ictinus_add_test(NAME streaming SOURCES package_test.cpp residency_test.cpp loader_test.cpp LIBS ictinus::streaming)
