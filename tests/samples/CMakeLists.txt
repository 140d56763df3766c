ictinus_add_test(NAME samples_common SOURCES camera_path_test.cpp LIBS ictinus_sample_common)

# Every numeric option's range, NaN and infinity included, per tool and sample:
# "target|option|value|other arguments" (the others make the rest of the line valid).
set(bad_options
  "pb_geometry_sample|--lod-k|nan|" "pb_geometry_sample|--lod-s|1.5|" "pb_geometry_sample|--pixel-error|-1|"
  "pb_texture_sample|--lod-k|inf|" "cbh_sample|--instances|0|" "occlusion_sample|--motion-margin|nan|"
  "shadows_sample|--sun-azimuth|nan|" "shadows_sample|--filter-radius|0|" "shlight_sample|--exposure|nan|"
  "shlight_sample|--haze|-1|" "shlight_sample|--fade|2|" "videosky_sample|--time|nan|" "videosky_sample|--speed|inf|"
  "streaming_sample|--video-budget|-5|" "streaming_sample|--upload-budget|0|" "streaming_sample|--io-latency|1e9|"
  "streaming_sample|--lod-k|nan|" "parthenon_demo|--statue-fade|nan|" "parthenon_demo|--day-speed|-1|"
  "parthenon_demo|--shadow-map|5|" "viewer|--frames|-1|" "viewer|--size|100000x100000|x.ply" "viewer|--up|w|"
  "viewer|--units|furlong|"
  "ictinus-pack|--cluster-triangles|0|x.ply,-o,x.ipb" "ictinus-pack|--max-memory|10|x.ply,-o,x.ipb"
  "ictinus-pack|--up|w|x.ply,-o,x.ipb" "ictinus-pack|--units|-1|x.ply,-o,x.ipb"
  "ictinus-pack|--jobs|0|x.ply,-o,x.ipb,--max-memory,100" "ictinus-pack|--max-memory|20|plan,x.ply,-o,w"
  "ictinus-pack|--cell-triangles|-5|plan,x.ply,-o,w" "ictinus-pack|--threads|-1|cell,w,0"
  "ictinus-sky|--latitude|nan|generate,-o,sky" "ictinus-sky|--turbidity|20|generate,-o,sky"
  "ictinus-sky|--time|nan|decode,x.isky,-o,x.exr" "ictinus-sky|--size|100000|encode,f.exr,-o,x.isky"
  "ictinus-scene|--triangles|10|parthenon,-q,-o,scene")
foreach(entry IN LISTS bad_options)
  string(REPLACE "," "|" entry "${entry}")
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 target)
  list(GET parts 1 option)
  list(GET parts 2 value)
  list(SUBLIST parts 3 -1 rest)
  if(NOT TARGET ${target})
    continue()
  endif()
  set(command $<TARGET_FILE:${target}> ${rest} ${option} ${value})
  if(target MATCHES "_sample$|_demo$|^viewer$")
    list(APPEND command --headless)
  endif()
  string(REPLACE ";" "," command "${command}")  # one argument; bad_option.cmake splits it
  add_test(NAME bad_option.${target}.${option}.${value}
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${command}" -DOPTION=${option} -DVALUE=${value}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_option.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(bad_option.${target}.${option}.${value} PROPERTIES LABELS unit)
endforeach()
