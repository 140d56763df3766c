ictinus_add_test(NAME core
  SOURCES
    math_test.cpp
    mesh_io_test.cpp
    image_test.cpp
    image_io_test.cpp
    output_file_test.cpp
    polygon_stream_test.cpp
  LIBS ictinus::core ictinus::core_io OpenEXR::OpenEXR opencv_core opencv_imgcodecs
)

# The SDK's headers under an engine's own GLM configuration (depth [0, 1], left-handed).
ictinus_add_test(NAME glm_defines SOURCES glm_defines_test.cpp LIBS ictinus::core ictinus::shadows)
target_compile_definitions(test_glm_defines PRIVATE GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_LEFT_HANDED)
