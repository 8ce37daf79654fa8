# The simulator: scenes, rendering and ground truth, and the virtual rig that simulated devices
# share, with its control protocol.
file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gridscan_sim STATIC ${sim_sources})
target_link_libraries(gridscan_sim PUBLIC gridscan_pipeline PRIVATE embree Threads::Threads)
