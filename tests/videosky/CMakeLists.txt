ictinus_add_test(NAME videosky
  SOURCES
    sky_model_test.cpp
    pipeline_test.cpp
  LIBS
    ictinus::videosky_bake ictinus::core_io
)
