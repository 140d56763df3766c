# One bad option of a tool or sample: it must exit 1 with exactly one line on
# stderr that names the option and the value, before doing any work.
# cmake -DCOMMAND=exe,arg,... -DOPTION=--lod-k -DVALUE=nan -P bad_option.cmake
string(REPLACE "," ";" COMMAND "${COMMAND}")
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines lines)
string(FIND "${err}" "${OPTION}" has_option)
string(FIND "${err}" "${VALUE}" has_value)
if(NOT rc EQUAL 1 OR NOT lines EQUAL 1 OR has_option EQUAL -1 OR has_value EQUAL -1)
  message(FATAL_ERROR "${COMMAND}: expected exit 1 and one line naming ${OPTION} and ${VALUE}; got exit ${rc} and\n${err}")
endif()
