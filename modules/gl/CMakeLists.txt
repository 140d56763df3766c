# gl: context (GLFW window or headless EGL), programs with #include, RAII
# objects, GPU timers and capture. The only module that talks to OpenGL directly,
# with the <module>_gl targets.
ictinus_add_module(NAME gl
  SOURCES
    src/context.cpp
    src/objects.cpp
    src/program.cpp
    src/timer.cpp
    src/capture.cpp
  PUBLIC
    ictinus::core
    PkgConfig::epoxy
  PRIVATE
    glfw
    opencv_core opencv_imgproc opencv_videoio
)
# Lets default_shader_dirs() find the source tree's shaders/ and the installed copy.
target_compile_definitions(ictinus_gl PRIVATE
  ICTINUS_SOURCE_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders"
  ICTINUS_INSTALL_SHADER_DIR="${CMAKE_INSTALL_FULL_DATADIR}/ictinus/shaders")
