# Installs the SDK into a scratch prefix and builds outside projects against it,
# as an engine would:
#   - per tier (TIERS: "tier|header" entries), a consumer that asks for that one
#     component and links it: the packages its configuration found and the
#     libraries on its link line must hold none of the heavy ones (FORBIDDEN), and
#     a runtime tier none of GL's either (FORBIDDEN_RUNTIME);
#   - the pipeline consumer, which packs MESH into a package that
#     `INSPECT --verify` accepts.
#
# cmake -DBUILD_DIR= -DWORK_DIR= -DSOURCE_DIR= -DGENERATOR= -DTIERS=a|h,b|h -DMESH= -DINSPECT= -P run_consumer.cmake
string(REPLACE "," ";" TIERS "${TIERS}")
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

# What no runtime or GL tier may find or link (case-insensitive patterns).
set(FORBIDDEN opencv openexr imath openmesh tinygltf embree zstd xxhash meshoptimizer)
# What a runtime (GL-free, header-only) tier may not link either.
set(FORBIDDEN_RUNTIME epoxy glfw libgl libegl ictinus_)

step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The link line of target `consumer` in a Ninja or Makefile build tree.
function(link_line build out)
  if(EXISTS ${build}/build.ninja)
    file(STRINGS ${build}/build.ninja lines REGEX "^  LINK_LIBRARIES = ")
  else()
    file(GLOB_RECURSE link_files ${build}/CMakeFiles/consumer.dir/link.txt)
    file(STRINGS ${link_files} lines)
  endif()
  set(${out} "${lines}" PARENT_SCOPE)
endfunction()

set(failures "")
foreach(entry IN LISTS TIERS)
  string(REPLACE "|" ";" parts ${entry})
  list(GET parts 0 tier)
  list(GET parts 1 header)
  set(build ${WORK_DIR}/${tier})
  step(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tier -B ${build} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix}
    -DTIER=${tier} -DHEADER=${header})
  step(${CMAKE_COMMAND} --build ${build})
  step(${build}/consumer)
  link_line(${build} line)
  file(READ ${build}/CMakeCache.txt cache)
  string(TOLOWER "${line}" line)
  string(TOLOWER "${cache}" cache)
  set(forbidden ${FORBIDDEN})
  if(NOT tier MATCHES "_gl$")
    list(APPEND forbidden ${FORBIDDEN_RUNTIME})
  endif()
  set(may_find "")
  if(tier STREQUAL "videosky_gl")  # the player's video decoder: OpenCV's videoio and the OpenCV libraries it links
    string(REGEX REPLACE "[^ ]*libopencv_(videoio|core|imgproc|imgcodecs)[^ ]*" "" line "${line}")
    set(may_find opencv)
  endif()
  foreach(pattern IN LISTS forbidden)
    if(line MATCHES "${pattern}")
      list(APPEND failures "${tier}: links ${pattern}: ${line}")
    endif()
    # A package found leaves <Package>_DIR (config mode) or pkgcfg_lib_<module>_<lib>
    # (pkg-config) in the cache; one never looked for leaves nothing.
    string(REGEX MATCH "\n(${pattern}[a-z0-9]*_dir|pkgcfg_lib_${pattern}[a-z0-9_]*):[a-z]+=[^\n]*" found "${cache}")
    if(found AND NOT found MATCHES "notfound$" AND NOT pattern STREQUAL may_find)
      string(STRIP "${found}" found)
      list(APPEND failures "${tier}: configuring found ${pattern} (${found})")
    endif()
  endforeach()
  message(STATUS "${tier}: ${line}")
endforeach()
if(failures)
  string(REPLACE ";" "\n  " failures "${failures}")
  message(FATAL_ERROR "tiers that bring what they must not:\n  ${failures}")
endif()

# The composition layer: the issue's five-line program, linked against ictinus::pipeline alone.
set(build ${WORK_DIR}/pipeline)
step(${CMAKE_COMMAND} -S ${SOURCE_DIR}/pipeline -B ${build} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix})
step(${CMAKE_COMMAND} --build ${build})
step(${build}/consumer ${MESH} ${WORK_DIR}/consumer.ipb)
step(${INSPECT} --verify ${WORK_DIR}/consumer.ipb)
link_line(${build} line)
message(STATUS "pipeline: ${line}")
message(STATUS "every tier's consumer built and ran against ${prefix}")

# A relocated install: the prefix moved after installing still finds its shaders,
# from the package config (ictinus_SHADER_DIR) and from a program in its bin/
# (gl::default_shader_dirs() looks beside the running program first), with no
# ICTINUS_SHADER_DIR set.
set(moved ${WORK_DIR}/moved)
file(RENAME ${prefix} ${moved})
set(build ${WORK_DIR}/relocated)
step(${CMAKE_COMMAND} -S ${SOURCE_DIR}/relocated -B ${build} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${moved})
step(${CMAKE_COMMAND} --build ${build})
file(COPY ${build}/consumer DESTINATION ${moved}/bin)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=ICTINUS_SHADER_DIR ${moved}/bin/consumer
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX REPLACE "\n$" "" out "${out}")
string(REPLACE "\n" ";" lines "${out}")
list(GET lines 0 exported)
list(GET lines 1 first)
file(REAL_PATH ${moved}/share/ictinus/shaders expected)
foreach(what IN ITEMS exported first)
  file(REAL_PATH "${${what}}" found)
  if(NOT rc EQUAL 0 OR NOT found STREQUAL expected)
    message(FATAL_ERROR "relocated install: ${what} shader folder is '${${what}}', expected ${expected} (rc ${rc})\n${out}\n${err}")
  endif()
endforeach()
if(EXISTS ${moved}/bin/occlusion_sample)  # an installed sample runs from the moved prefix
  step(${CMAKE_COMMAND} -E env --unset=ICTINUS_SHADER_DIR ${moved}/bin/occlusion_sample --headless --frames 1
    --size 64x36 --capture ${WORK_DIR}/relocated.png)
endif()
message(STATUS "the install moved to ${moved} finds its shaders")
