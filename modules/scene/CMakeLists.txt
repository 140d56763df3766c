# scene: the procedural Parthenon, the composite demo's default scene (generator,
# procedural marble, seeded noise). Preprocessing only.
ictinus_add_module(NAME scene_bake
  HEADERS parthenon.hpp
  SOURCES src/parthenon.cpp src/noise.cpp
  PUBLIC ictinus::core)
