ictinus_add_test(NAME core
  SOURCES
    math_test.cpp
    mesh_io_test.cpp
    image_io_test.cpp
  LIBS ictinus::core OpenEXR::OpenEXR opencv_core opencv_imgcodecs
)
