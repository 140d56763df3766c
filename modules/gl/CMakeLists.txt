# gl: context (GLFW window or headless EGL), programs with #include, RAII
# objects, GPU timers. The only module that talks to OpenGL directly, with the
# <module>_gl tiers. gl_capture: PNG frames and video files of what was drawn,
# for the samples (OpenCV's video writer), apart so no GL tier links it.
ictinus_add_module(NAME gl
  HEADERS context.hpp gl.hpp objects.hpp program.hpp timer.hpp
  SOURCES src/context.cpp src/objects.cpp src/program.cpp src/timer.cpp
  PUBLIC ictinus::core PkgConfig::epoxy
  PRIVATE glfw
  FIND epoxy glfw3)
# Lets default_shader_dirs() find an installed program's shaders relative to it
# (a relocated install), the source tree's shaders/, and the configured install's.
file(RELATIVE_PATH shaders_from_bindir "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_DATADIR}/ictinus/shaders")
target_compile_definitions(ictinus_gl PRIVATE
  ICTINUS_SHADER_DIR_FROM_BINDIR="${shaders_from_bindir}"
  ICTINUS_SOURCE_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders"
  ICTINUS_INSTALL_SHADER_DIR="${CMAKE_INSTALL_FULL_DATADIR}/ictinus/shaders")

ictinus_add_module(NAME gl_capture
  HEADERS capture.hpp
  SOURCES src/capture.cpp
  PUBLIC ictinus::gl
  PRIVATE ictinus::core_io opencv_core opencv_imgproc opencv_videoio
  FIND OpenCV)
