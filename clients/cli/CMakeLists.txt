# `gridscan`, the command-line client.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gridscan ${cli_sources})
target_link_libraries(gridscan PRIVATE gridscan_pipeline gridscan_sim CLI11::CLI11 gridscan_opencv
  nlohmann_json::nlohmann_json)
