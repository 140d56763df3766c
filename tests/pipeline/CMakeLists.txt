ictinus_add_test(NAME pipeline SOURCES out_of_core_test.cpp cells_test.cpp pack_scene_test.cpp package_io_test.cpp
  LIBS ictinus::pipeline ictinus::cbh_bake ictinus::core_io)
if(TARGET ictinus-pack AND TARGET ictinus-scene)
  target_sources(test_pipeline PRIVATE golden_package_test.cpp atomic_output_test.cpp pack_steps_cli_test.cpp)
  target_link_libraries(test_pipeline PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_pipeline PRIVATE PACK_EXE="$<TARGET_FILE:ictinus-pack>"
    SCENE_EXE="$<TARGET_FILE:ictinus-scene>")
  add_dependencies(test_pipeline ictinus-pack ictinus-scene)
endif()
