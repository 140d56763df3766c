# scene: the procedural Parthenon, the composite demo's default scene (generator,
# procedural marble, seeded noise). CPU only; depends on core.
ictinus_add_module(NAME scene
  SOURCES
    src/parthenon.cpp
    src/noise.cpp
  PUBLIC
    ictinus::core
)
