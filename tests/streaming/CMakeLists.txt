ictinus_add_test(NAME streaming SOURCES package_test.cpp residency_test.cpp range_allocator_test.cpp loader_test.cpp
  LIBS ictinus::pipeline_io ictinus::pb_geometry_bake ictinus::pb_texture_bake ictinus::cbh_bake ictinus::core_io)
# ictinus-inspect --verify on a textured package, where the tools are built.
if(TARGET ictinus-inspect)
  target_sources(test_streaming PRIVATE inspect_test.cpp)
  target_link_libraries(test_streaming PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_streaming PRIVATE INSPECT_EXE="$<TARGET_FILE:ictinus-inspect>")
  add_dependencies(test_streaming ictinus-inspect)
endif()
