ictinus_add_test(NAME cbh SOURCES hierarchy_test.cpp LIBS ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::core_io)
