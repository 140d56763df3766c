ictinus_add_sample(NAME cbh_sample SOURCES main.cpp LIBS ictinus::cbh_gl ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::pb_geometry_gl ictinus::pipeline_io)
# The camera recedes from the scene's centre to far away: the default path.
target_compile_definitions(cbh_sample PRIVATE CBH_RECEDING_PATH="${CMAKE_CURRENT_SOURCE_DIR}/receding.json")
