find_package(GTest REQUIRED)
include(GoogleTest)

# Real data fetched by scripts/setup.sh (Debian packages libcgal-demo and blender-data).
set(ICTINUS_DATA_DIR "${PROJECT_SOURCE_DIR}/.cache/data" CACHE PATH "Test data fetched by scripts/setup.sh")

if(ICTINUS_BUILD_TESTS)
  # CPU tests (label unit): also built and run under the sanitizers.
  foreach(dir IN ITEMS core pb_geometry occlusion pb_texture cbh streaming scene shlight videosky shadows pipeline slurm)
    add_subdirectory(${dir})
  endforeach()
  # Tests that need a GL context, glslang or an installed SDK (labels gl, install).
  if(ICTINUS_BUILD_GL_TESTS)
    foreach(dir IN ITEMS headers gl shaders pb_geometry_gl occlusion_gl pb_texture_gl cbh_gl streaming_gl pipeline_gl shlight_gl videosky_gl
                         shadows_gl parthenon_gl consumer)
      add_subdirectory(${dir})
    endforeach()
  endif()
  if(ICTINUS_BUILD_SAMPLES)
    add_subdirectory(samples)
  endif()
endif()
if(ICTINUS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(ICTINUS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
