# Installs the SDK into a scratch prefix and builds outside projects against it:
# per module, one consumer of its runtime tier and one of its GL tier, each
# asking for that component alone (run_consumer.cmake checks what they find and
# link), and the pipeline consumer, which packs a mesh.
set(tiers
  "core|ictinus/core/lod.hpp"
  "pb_geometry|ictinus/pb_geometry/progressive_mesh.hpp" "pb_geometry_gl|ictinus/pb_geometry/gl_renderer.hpp"
  "pb_texture|ictinus/pb_texture/texture_lod.hpp" "pb_texture_gl|ictinus/pb_texture/gl_renderer.hpp"
  "cbh|ictinus/cbh/hierarchy.hpp" "cbh_gl|ictinus/cbh/gl_renderer.hpp"
  "streaming|ictinus/streaming/residency.hpp" "streaming_gl|ictinus/streaming/gl_pages.hpp"
  "videosky|ictinus/videosky/playback.hpp" "videosky_gl|ictinus/videosky/gl_player.hpp"
  "shlight|ictinus/shlight/sh.hpp" "shlight_gl|ictinus/shlight/gl_renderer.hpp"
  "shadows|ictinus/shadows/pcf.hpp" "shadows_gl|ictinus/shadows/gl_shadows.hpp"
  "occlusion|ictinus/occlusion/visibility.hpp" "occlusion_gl|ictinus/occlusion/gl_culler.hpp")
string(REPLACE ";" "," tiers "${tiers}")  # a list through the command line
add_test(NAME install.each_tier_comes_alone
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    "-DTIERS=${tiers}"
    -DMESH=${ICTINUS_DATA_DIR}/meshes/bunny00.off
    -DINSPECT=$<TARGET_FILE:ictinus-inspect>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.each_tier_comes_alone PROPERTIES LABELS install TIMEOUT 900)

# The docs as a reader uses them, against the same kind of scratch install: every
# ```cpp block of README.md, docs/*.md, modules/*/README.md and samples/*/README.md
# compiles as it stands, against every tier; README.md's CMakeLists.txt builds.
get_property(all_tiers GLOBAL PROPERTY ICTINUS_TIERS)
string(REPLACE ";" "," all_tiers "${all_tiers}")
add_test(NAME install.doc_examples_compile
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/doc_examples
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/doc_examples
    -DGENERATOR=${CMAKE_GENERATOR}
    "-DTIERS=${all_tiers}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_doc_examples.cmake)
set_tests_properties(install.doc_examples_compile PROPERTIES LABELS install TIMEOUT 600)
