cmake_minimum_required(VERSION 3.25)
project(ictinus VERSION 0.1.0 DESCRIPTION "Progressive-buffer rendering SDK for huge scanned scenes" LANGUAGES CXX)

option(ICTINUS_BUILD_SAMPLES "Build samples/ (needs a GL context at run time)" ${PROJECT_IS_TOP_LEVEL})
option(ICTINUS_BUILD_TESTS "Build tests/ and register them with CTest" ${PROJECT_IS_TOP_LEVEL})
option(ICTINUS_BUILD_TOOLS "Build the command-line preprocessors in tools/" ${PROJECT_IS_TOP_LEVEL})
option(ICTINUS_BUILD_BENCHMARKS "Build tests/bench (Google Benchmark)" OFF)
option(ICTINUS_BUILD_GL_TESTS "With the tests: also those that need GL, glslang or an install" ON)
option(ICTINUS_SANITIZE "Instrument everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ICTINUS_SANITIZE_THREAD "Instrument everything with ThreadSanitizer" OFF)
option(ICTINUS_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
set(ICTINUS_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/ictinus")
include(IctinusHelpers)

if(ICTINUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ICTINUS_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(ICTINUS_BUILD_FUZZERS)
  # Coverage for libFuzzer in every library the targets link; the targets add the driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)  # checksums accepted: fuzz the decoders
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies of the modules themselves; samples, tests and tools find theirs below.
include(IctinusDependencies)

# Each module in three tiers at most (<m>, <m>_bake, <m>_gl; docs/architecture.md),
# in dependency order; pipeline is the one that knows several.
foreach(module IN ITEMS core gl pb_geometry cbh pb_texture streaming occlusion shadows shlight videosky scene pipeline)
  add_subdirectory(modules/${module})
endforeach()
ictinus_check_headers()

# What samples, tools and tests use beyond the modules' own dependencies.
if(ICTINUS_BUILD_SAMPLES OR ICTINUS_BUILD_TOOLS OR ICTINUS_BUILD_TESTS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  add_subdirectory(tools/common)
endif()

if(ICTINUS_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(ICTINUS_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(ICTINUS_BUILD_TESTS OR ICTINUS_BUILD_BENCHMARKS OR ICTINUS_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package: find_package(ictinus COMPONENTS <tier> ...) after cmake --install loads
# those tiers and what they link, and finds only their packages (tests/consumer).
include(CMakePackageConfigHelpers)
ictinus_write_component_table("${PROJECT_BINARY_DIR}/ictinusComponents.cmake")
configure_package_config_file(cmake/ictinusConfig.cmake.in "${PROJECT_BINARY_DIR}/ictinusConfig.cmake"
  INSTALL_DESTINATION "${ICTINUS_CMAKE_DIR}" PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/ictinusConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/ictinusConfig.cmake" "${PROJECT_BINARY_DIR}/ictinusConfigVersion.cmake"
  "${PROJECT_BINARY_DIR}/ictinusComponents.cmake" cmake/IctinusDependencies.cmake DESTINATION "${ICTINUS_CMAKE_DIR}")
install(DIRECTORY shaders/ DESTINATION "${CMAKE_INSTALL_DATADIR}/ictinus/shaders")
