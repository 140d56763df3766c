# Installs the SDK into a scratch prefix and builds a tiny outside project
# against it with find_package(ictinus COMPONENTS core gl): the exported
# targets, the package config and the installed headers and shaders must be
# enough on their own.
add_test(NAME install.consumer_builds_against_installed_sdk
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.consumer_builds_against_installed_sdk PROPERTIES LABELS install TIMEOUT 600)
