ictinus_add_test(NAME pb_texture
  SOURCES
    charts_test.cpp
    stretch_test.cpp
    bake_test.cpp
    texture_lod_test.cpp
    tetris_test.cpp
    coarse_atlas_test.cpp
    several_charts_test.cpp
  LIBS
    ictinus::pb_texture_bake
    ictinus::cbh_bake ictinus::pb_geometry_bake ictinus::core_io
)
# AO textures: the synthetic-callback checks and shlight's Embree caster on an analytic corner.
if(TARGET ictinus::shlight_bake)
  target_sources(test_pb_texture PRIVATE ao_texture_test.cpp)
  target_link_libraries(test_pb_texture PRIVATE ictinus::shlight_bake)
endif()
# ictinus-pack --textures, where the tools are built.
if(TARGET ictinus-pack)
  target_sources(test_pb_texture PRIVATE pack_test.cpp)
  target_link_libraries(test_pb_texture PRIVATE nlohmann_json::nlohmann_json ictinus::pipeline_io)
  target_compile_definitions(test_pb_texture PRIVATE PACK_EXE="$<TARGET_FILE:ictinus-pack>")
  add_dependencies(test_pb_texture ictinus-pack)
endif()
