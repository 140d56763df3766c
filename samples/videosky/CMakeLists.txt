ictinus_add_sample(NAME videosky_sample SOURCES main.cpp LIBS ictinus::videosky_gl ictinus::videosky_bake)
# The default camera: a slow orbit looking up toward the afternoon sun (west, -X).
target_compile_definitions(videosky_sample PRIVATE VIDEOSKY_ORBIT_PATH="${CMAKE_CURRENT_SOURCE_DIR}/orbit.json")
