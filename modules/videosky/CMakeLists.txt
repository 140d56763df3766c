# videosky: HDR video skybox (the talk's "Video Skybox" slides).
#   videosky       runtime: frame and flow interpolation, the .isky sidecar
#   videosky_bake  synthetic day (Preetham sky + clouds), resampling, SH range
#                  reduction, optic flow (OpenCV video), encoding (OpenCV videoio/FFmpeg)
#   videosky_gl    decode thread (OpenCV videoio), texture ring, warp shader
ictinus_add_module(NAME videosky
  HEADERS playback.hpp sidecar.hpp
  PUBLIC ictinus::core ictinus::shlight)

ictinus_add_module(NAME videosky_bake
  HEADERS preprocess.hpp sky_model.hpp
  SOURCES src/sky_model.cpp src/frames.cpp src/encode.cpp
  PUBLIC ictinus::videosky ictinus::shlight_bake  # the sun of each frame (extract_sun)
  PRIVATE ictinus::core_io opencv_core opencv_imgproc opencv_video opencv_videoio
  FIND OpenCV)

ictinus_add_module(NAME videosky_gl
  HEADERS gl_player.hpp decoder.hpp shaders/videosky/videosky_interface.h
  SOURCES gl/gl_player.cpp gl/decoder.cpp
  PUBLIC ictinus::videosky ictinus::gl
  PRIVATE opencv_core opencv_videoio
  FIND OpenCV)
