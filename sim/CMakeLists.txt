# The virtual rig: scenes, rendering and ground truth.
find_package(embree 3.13 REQUIRED)
file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# gridscan-simcam is its own target (simcam/CMakeLists.txt).
list(FILTER sim_sources EXCLUDE REGEX "/simcam/")
add_library(gridscan_sim STATIC ${sim_sources})
target_link_libraries(gridscan_sim PUBLIC gridscan_pipeline PRIVATE embree Threads::Threads)
add_subdirectory(simcam)
