# Every public header compiles alone, with only its own tier linked (the tier's
# include root holds its headers and nothing else, so an include of a tier it does
# not declare fails here), and in either order with the engine's own GLM, whose
# glm::vec4 keeps its .r/.g/.b/.a (no GLM define is forced on the host).
# One object library per tier, two translation units per header; built with the
# tests, so a header that breaks any of this fails the build.
get_property(tiers GLOBAL PROPERTY ICTINUS_TIERS)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
foreach(tier IN LISTS tiers)
  get_property(headers GLOBAL PROPERTY ICTINUS_TIER_HEADERS_${tier})
  string(REGEX REPLACE "_(gl|bake|io|capture)$" "" module ${tier})
  set(sources "")
  foreach(header IN LISTS headers)
    get_filename_component(name ${header} NAME)
    string(MAKE_C_IDENTIFIER "${tier}_${name}" id)
    set(include "#include <ictinus/${module}/${name}>")
    set(use_glm "static_assert(sizeof(glm::vec4{}.r) == sizeof(float), \"glm::vec4::r\");")
    file(CONFIGURE OUTPUT ${generated}/${id}_alone.cpp
      CONTENT "// ${name} first, alone; then the engine's GLM.\n${include}\n${include}\n#include <glm/glm.hpp>\n${use_glm}\n")
    file(CONFIGURE OUTPUT ${generated}/${id}_after_glm.cpp
      CONTENT "// The engine's GLM first, then ${name}.\n#include <glm/glm.hpp>\n${include}\n${use_glm}\n")
    list(APPEND sources ${generated}/${id}_alone.cpp ${generated}/${id}_after_glm.cpp)
  endforeach()
  if(sources)
    add_library(header_check_${tier} OBJECT ${sources})
    target_link_libraries(header_check_${tier} PRIVATE ictinus::${tier})
    target_compile_options(header_check_${tier} PRIVATE ${ICTINUS_WARNINGS} -O0 -g0)
  endif()
endforeach()
