# Installs the SDK into a scratch prefix and checks the docs against it, as a
# reader would use them:
#   - every ```cpp block of README.md, docs/*.md, modules/*/README.md and
#     samples/*/README.md is a complete translation unit: each is written to its
#     own file, named after its markdown file and block number
#     (modules/shlight/README.md's first: modules_shlight_README_md_1.cpp, with a
#     #line directive so the compiler's errors name the markdown file and line),
#     and doc_examples/ compiles them all as objects against every tier (TIERS);
#   - the ```cmake block of README.md that calls find_package(ictinus) is a
#     complete CMakeLists.txt: it is configured as written, with
#     doc_examples/readme_main.cpp as its main.cpp, built and run.
#
# cmake -DBUILD_DIR= -DWORK_DIR= -DSOURCE_DIR= -DPROJECT_DIR= -DGENERATOR= -DTIERS=a,b -P run_doc_examples.cmake
#   SOURCE_DIR: the SDK's source tree (where the markdown files are);
#   PROJECT_DIR: tests/consumer/doc_examples.
string(REPLACE "," ";" TIERS "${TIERS}")
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
set(examples ${WORK_DIR}/examples)
file(MAKE_DIRECTORY ${examples})

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

# Stand-ins for \ ; [ ] while markdown lines are list elements (control
# characters, which no markdown file holds).
string(ASCII 1 escape_backslash)
string(ASCII 2 escape_semicolon)
string(ASCII 3 escape_open)
string(ASCII 4 escape_close)

# doc_blocks(FILE LANGUAGE OUT): the ```LANGUAGE blocks of FILE, as a list of
# "LINE|TEXT" entries (LINE: the markdown line of the block's first code line),
# TEXT escaped (block_text() unescapes it) so that it stays one list element.
function(doc_blocks file language out)
  file(READ ${file} content)
  string(REPLACE "\\" "${escape_backslash}" content "${content}")
  string(REPLACE ";" "${escape_semicolon}" content "${content}")
  string(REPLACE "[" "${escape_open}" content "${content}")
  string(REPLACE "]" "${escape_close}" content "${content}")
  string(REPLACE "\n" ";" lines "${content}")
  set(blocks "")
  set(inside "")  # the open fence's language while in a block
  set(number 0)
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    if(inside STREQUAL "")
      if(line MATCHES "^ *```+ *([A-Za-z0-9+_-]*)")
        set(inside "${CMAKE_MATCH_1}")
        if(inside STREQUAL "")
          set(inside "-")
        endif()
        math(EXPR first "${number} + 1")
        set(text "")
      endif()
    elseif(line MATCHES "^ *```+ *$")
      if(inside STREQUAL language)
        list(APPEND blocks "${first}|${text}")
      endif()
      set(inside "")
    else()
      string(APPEND text "${line}\n")
    endif()
  endforeach()
  if(NOT inside STREQUAL "")
    message(FATAL_ERROR "${file}: a ``` block opened before line ${first} is never closed")
  endif()
  set(${out} "${blocks}" PARENT_SCOPE)
endfunction()

# The markdown text of a doc_blocks() entry, unescaped.
function(block_text entry out_line out_text)
  string(FIND "${entry}" "|" bar)
  string(SUBSTRING "${entry}" 0 ${bar} line)
  math(EXPR bar "${bar} + 1")
  string(SUBSTRING "${entry}" ${bar} -1 text)
  string(REPLACE "${escape_backslash}" "\\" text "${text}")
  string(REPLACE "${escape_semicolon}" ";" text "${text}")
  string(REPLACE "${escape_open}" "[" text "${text}")
  string(REPLACE "${escape_close}" "]" text "${text}")
  set(${out_line} ${line} PARENT_SCOPE)
  set(${out_text} "${text}" PARENT_SCOPE)
endfunction()

step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# Every C++ block, one file each.
file(GLOB docs RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/README.md ${SOURCE_DIR}/docs/*.md ${SOURCE_DIR}/modules/*/README.md ${SOURCE_DIR}/samples/*/README.md)
list(SORT docs)
set(sources "")
foreach(doc IN LISTS docs)
  doc_blocks(${SOURCE_DIR}/${doc} cpp blocks)
  set(index 0)
  foreach(entry IN LISTS blocks)
    math(EXPR index "${index} + 1")
    block_text("${entry}" line text)
    string(MAKE_C_IDENTIFIER "${doc}" name)
    set(name ${name}_${index})
    file(WRITE ${examples}/${name}.cpp "#line ${line} \"${doc}\"\n${text}")
    list(APPEND sources ${name})
    set(where_${name} "${doc}, cpp block ${index} (line ${line})")
  endforeach()
endforeach()
list(LENGTH sources count)
if(count EQUAL 0)
  message(FATAL_ERROR "no ```cpp block in ${docs}")
endif()
message(STATUS "${count} C++ examples in ${SOURCE_DIR}")

# One configure, one build of every example; -k 0 (Ninja) / -k (Make): all of them
# are compiled, and those that left no object are the ones named below.
set(build ${WORK_DIR}/build)
string(REPLACE ";" "," tier_list "${TIERS}")
step(${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${build} -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix}
  -DEXAMPLES_DIR=${examples} "-DTIERS=${tier_list}")
if(GENERATOR MATCHES "Ninja")
  set(keep_going -k 0)
else()
  set(keep_going -k)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} -- ${keep_going}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  set(failed "")
  foreach(name IN LISTS sources)
    file(GLOB_RECURSE object ${build}/${name}.cpp.o ${build}/${name}.cpp.obj)
    if(NOT object)
      list(APPEND failed "${where_${name}}: ${examples}/${name}.cpp")
    endif()
  endforeach()
  string(REPLACE ";" "\n  " failed "${failed}")
  message("${out}\n${err}")  # the compiler's errors, as it wrote them
  message(FATAL_ERROR "C++ examples in the docs that do not compile against the installed SDK "
    "(each must be a complete translation unit: its own #includes, ictinus:: names; errors above):\n  ${failed}")
endif()
message(STATUS "every C++ example compiled against ${prefix}")

# README.md's CMakeLists.txt for a project of one's own, exactly as written.
doc_blocks(${SOURCE_DIR}/README.md cmake blocks)
set(readme_project "")
foreach(entry IN LISTS blocks)
  block_text("${entry}" line text)
  if(text MATCHES "find_package\\(ictinus[ )]")
    set(readme_project "${text}")
    set(readme_line ${line})
    break()
  endif()
endforeach()
if(readme_project STREQUAL "")
  message(FATAL_ERROR "README.md: no ```cmake block with find_package(ictinus ...)")
endif()
set(project ${WORK_DIR}/readme_project)
file(WRITE ${project}/CMakeLists.txt "${readme_project}")
file(COPY_FILE ${PROJECT_DIR}/readme_main.cpp ${project}/main.cpp)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${project} -B ${project}/build -G ${GENERATOR} -DCMAKE_PREFIX_PATH=${prefix}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${project}/build RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "README.md, cmake block at line ${readme_line} (${project}/CMakeLists.txt), "
    "with tests/consumer/doc_examples/readme_main.cpp as main.cpp, does not build against the installed SDK:\n${out}\n${err}")
endif()
if(NOT readme_project MATCHES "add_executable\\(([A-Za-z0-9_.+-]+)")
  message(FATAL_ERROR "README.md, cmake block at line ${readme_line}: no add_executable()")
endif()
step(${project}/build/${CMAKE_MATCH_1})
message(STATUS "README.md's CMakeLists.txt (line ${readme_line}) built and ran against ${prefix}")
