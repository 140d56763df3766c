ictinus_add_test(NAME shadows_gl SOURCES shadows_gl_test.cpp LIBS ictinus::shadows_gl ictinus::gl_capture ictinus::core_io LABELS gl)
ictinus_add_sample_test(NAME shadows_sample SAMPLE shadows_sample SOURCES shadows_sample_test.cpp LIBS ictinus::core ictinus::core_io)
# The sample's scene (samples/shadows/scene.hpp) builds on samples/common/shapes.hpp.
target_include_directories(test_shadows_gl PRIVATE ${PROJECT_SOURCE_DIR}/samples/common)
