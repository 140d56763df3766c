# videosky: HDR video skybox (the talk's "Video Skybox" slides).
# Runtime (header-only, GL-free): include/ictinus/videosky/playback.hpp.
# Compiled preprocess: synthetic day (Preetham sky + clouds), resampling, SH range
# reduction, optic flow (OpenCV video), encode/decode (OpenCV videoio/FFmpeg), sidecar.
ictinus_add_module(NAME videosky
  SOURCES
    src/sky_model.cpp
    src/frames.cpp
    src/sidecar.cpp
    src/encode.cpp
    src/decoder.cpp
  PUBLIC
    ictinus::core
    ictinus::shlight
  PRIVATE
    opencv_core opencv_imgproc opencv_video opencv_videoio
)
# GL part: decoder ring -> texture array -> warp shader (include/ictinus/videosky/gl_player.hpp).
ictinus_add_module(NAME videosky_gl SOURCES gl/gl_player.cpp PUBLIC ictinus::videosky ictinus::gl)
