# The third-party packages the SDK's tiers link, all from Debian 12
# (scripts/setup.sh installs them), by the key a tier names in
# ictinus_add_module(FIND ...). Shared by the build, which finds them all, and by
# the installed package config, which finds only those of the components asked
# for (ictinusConfig.cmake), so both see exactly the same targets.
include(CMakeFindDependencyMacro)

# _ictinus_find(<package> [args]): find_package in the build, find_dependency in a
# package config (where a missing package makes the component not found).
macro(_ictinus_find name)
  if(CMAKE_FIND_PACKAGE_NAME)  # inside ictinusConfig.cmake
    find_dependency(${name} ${ARGN})
  else()
    find_package(${name} ${ARGN} REQUIRED)
  endif()
endmacro()

macro(_ictinus_find_pkg_config target module)
  if(NOT TARGET PkgConfig::${target})
    _ictinus_find(PkgConfig)
    pkg_check_modules(${target} REQUIRED IMPORTED_TARGET ${module})
  endif()
endmacro()

# ictinus_find_dependency(<key>): one key, one package, one purpose.
macro(ictinus_find_dependency key)
  if(NOT _ictinus_found_${key})
    set(_ictinus_found_${key} TRUE)
    if("${key}" STREQUAL "glm")  # core: vector math
      _ictinus_find(glm)
    elseif("${key}" STREQUAL "TinyGLTF")  # core_io: glTF 2.0
      _ictinus_find(TinyGLTF)
    elseif("${key}" STREQUAL "OpenEXR")  # core_io: EXR images
      _ictinus_find(OpenEXR)
    elseif("${key}" STREQUAL "OpenCV")  # core_io: PNG/JPEG/HDR; gl_capture, videosky: video; videosky_bake: optic flow
      _ictinus_find(OpenCV COMPONENTS core imgproc imgcodecs videoio video)
    elseif("${key}" STREQUAL "meshoptimizer")  # pb_geometry_bake: vertex-cache order; streaming_bake: codecs
      _ictinus_find(meshoptimizer)
    elseif("${key}" STREQUAL "Eigen3")  # pb_texture_bake: sparse solvers for the chart embeddings
      _ictinus_find(Eigen3 3.3 NO_MODULE)
    elseif("${key}" STREQUAL "zstd")  # streaming_bake: chunk compression (target zstd::libzstd_shared)
      _ictinus_find(zstd)
    elseif("${key}" STREQUAL "embree")  # shlight_bake: ray casts for AO and bent normals
      _ictinus_find(embree 3)
    elseif("${key}" STREQUAL "nlohmann_json")  # pipeline: the out-of-core job list and cell reports
      _ictinus_find(nlohmann_json)
    elseif("${key}" STREQUAL "epoxy")  # gl: GL and EGL entry points
      _ictinus_find_pkg_config(epoxy epoxy)
    elseif("${key}" STREQUAL "glfw3")  # gl: windows
      _ictinus_find(glfw3)
    else()
      message(FATAL_ERROR "ictinus_find_dependency: unknown package key '${key}'")
    endif()
  endif()
endmacro()

# The build finds every package once, at the top level, so every folder sees the
# same imported targets.
if(NOT CMAKE_FIND_PACKAGE_NAME)
  foreach(_ictinus_key IN ITEMS glm TinyGLTF OpenEXR OpenCV meshoptimizer Eigen3 zstd embree nlohmann_json epoxy glfw3)
    ictinus_find_dependency(${_ictinus_key})
  endforeach()
endif()
