# test_scene: the procedural Parthenon (CPU only, small budgets).
ictinus_add_test(NAME scene
  SOURCES
    parthenon_test.cpp
  LIBS
    ictinus::scene_bake
    ictinus::pb_geometry_bake ictinus::core_io
)

# test_scene_tool: runs ictinus-scene (only where tools are built).
if(TARGET ictinus-scene)
  ictinus_add_test(NAME scene_tool
    SOURCES
      tool_test.cpp
    LIBS
      ictinus::core ictinus::core_io
      nlohmann_json::nlohmann_json
  )
  target_compile_definitions(test_scene_tool PRIVATE TOOL_EXE="$<TARGET_FILE:ictinus-scene>")
  add_dependencies(test_scene_tool ictinus-scene)
endif()
