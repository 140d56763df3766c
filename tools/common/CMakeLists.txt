# ictinus_cli: the command-line habits the tools and samples share (cli.hpp).
add_library(ictinus_cli INTERFACE)
target_include_directories(ictinus_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ictinus_cli INTERFACE ictinus::core CLI11::CLI11)
