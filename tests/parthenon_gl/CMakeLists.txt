ictinus_add_sample_test(NAME parthenon_demo SAMPLE parthenon_demo SOURCES demo_test.cpp LIBS ictinus::core ictinus::core_io)
# One scene and sky cache for every test of the executable (made by the first that needs it).
if(TARGET test_parthenon_demo)
  target_compile_definitions(test_parthenon_demo PRIVATE PARTHENON_TEST_CACHE="${CMAKE_CURRENT_BINARY_DIR}/cache")
endif()
