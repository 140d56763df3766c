ictinus_add_test(NAME shlight
  SOURCES
    sh_test.cpp
    sky_test.cpp
    bake_test.cpp
    sun_test.cpp
  LIBS
    ictinus::shlight_bake ictinus::core_io
)
