# core: math, bounds, camera, views, results and callbacks (header-only, GLM),
# plus mesh and image IO (compiled, behind the heavy readers).
ictinus_add_module(NAME core
  SOURCES
    src/mesh_io.cpp
    src/mesh_ops.cpp
    src/image_io.cpp
  PUBLIC
    glm::glm
  PRIVATE
    OpenMeshCore
    TinyGLTF::TinyGLTF
    OpenEXR::OpenEXR
    opencv_core opencv_imgproc opencv_imgcodecs
)
