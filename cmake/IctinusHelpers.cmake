# ictinus_add_module(), ictinus_add_sample(), ictinus_add_test(): every module,
# sample and test is declared through these, so warnings, include paths, install
# rules and CTest labels are the same everywhere.

set(ICTINUS_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND ICTINUS_WARNINGS -Wshadow=local)  # GCC's; clang (the fuzz build) has no such level
endif()

# ictinus_add_module(NAME <tier> [HEADERS ...] [SOURCES ...] [PUBLIC ...] [PRIVATE ...] [FIND ...])
#
# One tier of a module (docs/architecture.md, "Modules, in three tiers each"): `<m>` (runtime,
# header-only), `<m>_bake` (preprocessing) or `<m>_gl` (OpenGL); `core_io` and
# `gl_capture` are tiers of core and gl. Defines target ictinus_<tier>, alias and
# export name ictinus::<tier>.
#
# HEADERS are the tier's public headers, by name under include/ictinus/<m>/, or a
# path under shaders/ for a header shared with GLSL (installed as
# <ictinus/<m>/name>). Each tier sees only its own headers and those of the tiers
# it links: its include root is a folder of links to exactly its HEADERS, so a
# target that includes a header of a tier it does not link fails to compile.
# Every header under include/ belongs to exactly one tier (checked at the end of
# configuration, ictinus_check_headers()).
#
# FIND names the third-party packages the tier links (keys of
# ictinus_find_dependency() in IctinusDependencies.cmake); the installed package
# config looks for exactly those of the components a consumer asks for.
# With no SOURCES the tier is header-only (an INTERFACE target).
function(ictinus_add_module)
  cmake_parse_arguments(ARG "" "NAME" "HEADERS;SOURCES;PUBLIC;PRIVATE;FIND" ${ARGN})
  set(target ictinus_${ARG_NAME})
  string(REGEX REPLACE "_(gl|bake|io|capture)$" "" module ${ARG_NAME})
  foreach(package IN LISTS ARG_FIND)
    ictinus_find_dependency(${package})
  endforeach()

  # The tier's include root: links to its headers, nothing else.
  set(root ${PROJECT_BINARY_DIR}/include_tiers/${ARG_NAME})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root}/ictinus/${module})
  set(header_files "")
  foreach(header IN LISTS ARG_HEADERS)
    if(header MATCHES "^shaders/")
      set(source ${PROJECT_SOURCE_DIR}/${header})
    else()
      set(source ${PROJECT_SOURCE_DIR}/include/ictinus/${module}/${header})
    endif()
    if(NOT EXISTS ${source})
      message(FATAL_ERROR "ictinus_add_module(${ARG_NAME}): no header ${source}")
    endif()
    get_filename_component(name ${header} NAME)
    file(CREATE_LINK ${source} ${root}/ictinus/${module}/${name} SYMBOLIC)
    list(APPEND header_files ${source})
    set_property(GLOBAL APPEND PROPERTY ICTINUS_CLAIMED_HEADERS "${source}=${ARG_NAME}")
  endforeach()
  set_property(GLOBAL APPEND PROPERTY ICTINUS_TIERS ${ARG_NAME})
  set_property(GLOBAL PROPERTY ICTINUS_TIER_HEADERS_${ARG_NAME} "${ARG_HEADERS}")

  if(ARG_SOURCES)
    add_library(${target} STATIC ${ARG_SOURCES})
    set(scope PUBLIC)
    target_compile_options(${target} PRIVATE ${ICTINUS_WARNINGS})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  else()
    if(ARG_PRIVATE)
      message(FATAL_ERROR "ictinus_add_module(${ARG_NAME}): a header-only tier has no PRIVATE dependencies")
    endif()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
  target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${root}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} ${scope} cxx_std_20)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME} OUTPUT_NAME ictinus_${ARG_NAME})
  add_library(ictinus::${ARG_NAME} ALIAS ${target})

  # Install: one export file per tier, so a consumer's config loads only the tiers it asks for.
  install(TARGETS ${target} EXPORT ictinus_${ARG_NAME}_targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT ictinus_${ARG_NAME}_targets NAMESPACE ictinus:: FILE ictinus_${ARG_NAME}_targets.cmake
    DESTINATION ${ICTINUS_CMAKE_DIR})
  if(header_files)
    install(FILES ${header_files} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ictinus/${module})
  endif()
  # What the package config needs: the ictinus tiers this one links and the packages it finds.
  set(tiers "")
  foreach(dependency IN LISTS ARG_PUBLIC ARG_PRIVATE)
    if(dependency MATCHES "^ictinus::(.+)$")
      list(APPEND tiers ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL APPEND_STRING PROPERTY ICTINUS_COMPONENT_TABLE
    "set(_ictinus_tiers_${ARG_NAME} \"${tiers}\")\nset(_ictinus_packages_${ARG_NAME} \"${ARG_FIND}\")\n")
endfunction()

# ictinus_check_headers(): after every module, fails configuration if a header
# under include/ belongs to no tier or to two.
function(ictinus_check_headers)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/include/*.h)
  get_property(claims GLOBAL PROPERTY ICTINUS_CLAIMED_HEADERS)
  foreach(header IN LISTS headers)
    set(owners "")
    foreach(claim IN LISTS claims)
      if(claim MATCHES "^(.*)=([^=]+)$" AND CMAKE_MATCH_1 STREQUAL header)
        list(APPEND owners ${CMAKE_MATCH_2})
      endif()
    endforeach()
    list(LENGTH owners n)
    if(NOT n EQUAL 1)
      message(FATAL_ERROR "${header}: claimed by ${n} tiers (${owners}); list it in the HEADERS of one ictinus_add_module()")
    endif()
  endforeach()
endfunction()

# ictinus_write_component_table(FILE): the tiers' dependencies, for ictinusConfig.cmake.
function(ictinus_write_component_table file)
  get_property(table GLOBAL PROPERTY ICTINUS_COMPONENT_TABLE)
  get_property(tiers GLOBAL PROPERTY ICTINUS_TIERS)
  file(WRITE ${file} "# Generated by ictinus_write_component_table(): each tier's ictinus tiers and packages.\n"
    "set(_ictinus_all_tiers \"${tiers}\")\n${table}")
endfunction()
# ictinus_add_sample(NAME <executable> SOURCES ... [LIBS ...])
function(ictinus_add_sample)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_compile_options(${ARG_NAME} PRIVATE ${ICTINUS_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ictinus_sample_common ${ARG_LIBS})
  # samples/common/cache.hpp's data_root() when ICTINUS_DATA_DIR is not set.
  target_compile_definitions(${ARG_NAME} PRIVATE ICTINUS_SAMPLES_DATA_DIR="${PROJECT_SOURCE_DIR}/.cache/data")
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS ${ARG_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# ictinus_add_test(NAME <module> SOURCES ... [LIBS ...] [LABELS ...])
# One GoogleTest executable per module: test_<module>. Each TEST() becomes its own
# CTest test, labelled with LABELS (default: unit), run from the build directory.
# Tests that need the real data (scripts/setup.sh) find it through ICTINUS_DATA_DIR.
function(ictinus_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set(target test_${ARG_NAME})
  add_executable(${target} ${ARG_SOURCES})
  target_compile_options(${target} PRIVATE ${ICTINUS_WARNINGS})
  target_link_libraries(${target} PRIVATE GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${target} PRIVATE
    ICTINUS_DATA_DIR="${ICTINUS_DATA_DIR}" ICTINUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ICTINUS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  gtest_discover_tests(${target} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# ictinus_add_sample_test(NAME <name> SAMPLE <executable> SOURCES ... [LIBS ...])
# A GL-labelled test that runs a sample's executable, named by SAMPLE_EXE in the
# test's code. Skipped where samples are not built.
function(ictinus_add_sample_test)
  cmake_parse_arguments(ARG "" "NAME;SAMPLE" "SOURCES;LIBS" ${ARGN})
  if(NOT TARGET ${ARG_SAMPLE})
    return()
  endif()
  ictinus_add_test(NAME ${ARG_NAME} SOURCES ${ARG_SOURCES} LIBS ${ARG_LIBS} nlohmann_json::nlohmann_json LABELS gl)
  target_compile_definitions(test_${ARG_NAME} PRIVATE SAMPLE_EXE="$<TARGET_FILE:${ARG_SAMPLE}>")
  add_dependencies(test_${ARG_NAME} ${ARG_SAMPLE})
endfunction()
