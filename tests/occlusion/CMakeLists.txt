ictinus_add_test(NAME occlusion SOURCES visibility_test.cpp depth_pyramid_test.cpp two_pass_test.cpp LIBS ictinus::occlusion)
