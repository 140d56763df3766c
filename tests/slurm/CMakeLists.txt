# ictinus-pack --slurm (tools/ictinus-pack/slurm.cpp) on a one-node Slurm cluster
# started on this machine (one_node_slurm.sh; needs root and the packages
# slurm-wlm and munge of scripts/setup.sh). Label slurm, not unit: the sanitizer
# build (ctest -L unit) does not run them. The cluster is the fixture
# slurm_cluster: started once before these tests and always stopped after them; if
# it cannot start, slurm.cluster_start fails with one line saying why, and the
# tests that need it are not run (and reported as failed).
set(cluster_dir ${CMAKE_CURRENT_BINARY_DIR}/cluster)
set(slurm_environment "SLURM_CONF=${cluster_dir}/slurm.conf")

add_test(NAME slurm.cluster_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/one_node_slurm.sh start ${cluster_dir})
add_test(NAME slurm.cluster_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/one_node_slurm.sh stop ${cluster_dir})
set_tests_properties(slurm.cluster_start PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm TIMEOUT 60)
set_tests_properties(slurm.cluster_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm TIMEOUT 60)

# run_slurm_pack with a stand-in for ictinus-pack's cell and merge: slurm.cpp
# compiled in, so the test does not wait on the tool's main.
add_executable(test_slurm slurm_pack_test.cpp ${PROJECT_SOURCE_DIR}/tools/ictinus-pack/slurm.cpp)
target_include_directories(test_slurm PRIVATE ${PROJECT_SOURCE_DIR}/tools/ictinus-pack)
target_compile_options(test_slurm PRIVATE ${ICTINUS_WARNINGS})
target_link_libraries(test_slurm PRIVATE GTest::gtest GTest::gtest_main ictinus::core)
target_compile_definitions(test_slurm PRIVATE STAND_IN_PACK="${CMAKE_CURRENT_SOURCE_DIR}/stand_in_pack.sh"
  SLURM_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/work" SLURM_TEST_CONF="${cluster_dir}/slurm.conf")
set_target_properties(test_slurm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
gtest_discover_tests(test_slurm TEST_PREFIX slurm. DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slurm
  FIXTURES_REQUIRED slurm_cluster ENVIRONMENT "${slurm_environment}" TIMEOUT 300)

# The real thing: a generated Parthenon packed locally (--jobs 2) and through the
# cluster (--slurm) must give byte-identical packages.
if(TARGET ictinus-pack AND TARGET ictinus-scene)
  add_test(NAME slurm.pack_matches_local
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_pack_test.sh $<TARGET_FILE:ictinus-pack>
            $<TARGET_FILE:ictinus-scene> ${CMAKE_CURRENT_BINARY_DIR}/pack)
  set_tests_properties(slurm.pack_matches_local PROPERTIES LABELS slurm FIXTURES_REQUIRED slurm_cluster
    ENVIRONMENT "${slurm_environment}" TIMEOUT 600)
endif()
