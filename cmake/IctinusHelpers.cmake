# ictinus_add_module(), ictinus_add_sample(), ictinus_add_test(): every module,
# sample and test is declared through these, so warnings, include paths, install
# rules and CTest labels are the same everywhere.

set(ICTINUS_WARNINGS -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND ICTINUS_WARNINGS -Wshadow=local)  # GCC's; clang (the fuzz build) has no such level
endif()

# ictinus_add_module(NAME <name> [SOURCES ...] [PUBLIC ...] [PRIVATE ...])
# Defines target ictinus_<name>, alias ictinus::<name>, exported as ictinus::<name>.
# With no SOURCES the module is header-only (an INTERFACE target).
# Names ending in _gl are the GL parts of a module; their headers live with the module's.
function(ictinus_add_module)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target ictinus_${ARG_NAME})
  if(ARG_SOURCES)
    add_library(${target} STATIC ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_options(${target} PRIVATE ${ICTINUS_WARNINGS})
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(${target} INTERFACE cxx_std_20)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME} OUTPUT_NAME ictinus_${ARG_NAME})
  add_library(ictinus::${ARG_NAME} ALIAS ${target})
  install(TARGETS ${target} EXPORT ictinusTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  string(REGEX REPLACE "_gl$" "" header_dir ${ARG_NAME})
  if(EXISTS ${PROJECT_SOURCE_DIR}/include/ictinus/${header_dir})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ictinus/${header_dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ictinus)
  endif()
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
