ictinus_add_sample(NAME occlusion_sample SOURCES main.cpp LIBS ictinus::occlusion_gl)
# The walk through the colonnade, the default camera path.
target_compile_definitions(occlusion_sample PRIVATE OCCLUSION_WALK_PATH="${CMAKE_CURRENT_SOURCE_DIR}/walk.json")
