ictinus_add_sample(NAME streaming_sample SOURCES main.cpp LIBS ictinus::pipeline_gl ictinus::pipeline)
# Flies in to the scene and out again: every LOD becomes active somewhere.
target_compile_definitions(streaming_sample PRIVATE STREAMING_APPROACH_PATH="${CMAKE_CURRENT_SOURCE_DIR}/approach.json")
