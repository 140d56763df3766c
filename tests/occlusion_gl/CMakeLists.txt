ictinus_add_test(NAME occlusion_gl SOURCES gl_culler_test.cpp depth_pyramid_test.cpp two_pass_test.cpp LIBS ictinus::occlusion_gl ictinus::gl_capture ictinus::core_io LABELS gl)
ictinus_add_sample_test(NAME occlusion_sample SAMPLE occlusion_sample SOURCES occlusion_sample_test.cpp LIBS ictinus::core ictinus::core_io)
