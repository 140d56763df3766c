ictinus_add_test(NAME pb_geometry
  SOURCES
    build_test.cpp
    chart_uvs_test.cpp
  LIBS
    ictinus::pb_geometry_bake ictinus::core_io
)
