# The third-party packages the SDK's modules link, all from Debian 12
# (scripts/setup.sh installs them). Shared by the build and by the installed
# package config, so a consumer of the installed SDK finds exactly the same ones.
include(CMakeFindDependencyMacro)

macro(_ictinus_find name)
  if(CMAKE_FIND_PACKAGE_NAME)  # inside ictinusConfig.cmake
    find_dependency(${name} ${ARGN})
  else()
    find_package(${name} ${ARGN} REQUIRED)
  endif()
endmacro()

# core: GLM for math; OpenMesh, tinygltf, OpenEXR and OpenCV for mesh and image IO.
_ictinus_find(glm)
_ictinus_find(OpenMesh)
_ictinus_find(TinyGLTF)
_ictinus_find(OpenEXR)
_ictinus_find(OpenCV COMPONENTS core imgproc imgcodecs videoio video)

# pb_geometry: meshoptimizer for vertex-cache order and ACMR/ATVR.
_ictinus_find(meshoptimizer)

# pb_texture: Eigen's sparse solvers for the chart embeddings.
_ictinus_find(Eigen3 3.3 NO_MODULE)

# streaming: zstd compresses package chunks (config package, target zstd::libzstd_shared).
_ictinus_find(zstd)

# shlight: Embree ray casts for ambient occlusion and bent normals.
_ictinus_find(embree 3)

# gl: libepoxy loads GL and EGL entry points; GLFW makes windows.
find_package(PkgConfig QUIET)
if(NOT TARGET PkgConfig::epoxy)
  if(CMAKE_FIND_PACKAGE_NAME)
    find_dependency(PkgConfig)
  else()
    find_package(PkgConfig REQUIRED)
  endif()
  pkg_check_modules(epoxy REQUIRED IMPORTED_TARGET epoxy)
endif()
_ictinus_find(glfw3)

# streaming: xxHash checksums package chunks (pkg-config only on Debian 12).
if(NOT TARGET PkgConfig::xxhash)
  pkg_check_modules(xxhash REQUIRED IMPORTED_TARGET libxxhash)
endif()
