# The Camera and Projector interfaces, one folder per backend, and the factory that makes them
# from URIs. The sim backends image the simulated rig, so drivers depend on sim.
file(GLOB_RECURSE drivers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gridscan_drivers STATIC ${drivers_sources})
target_link_libraries(gridscan_drivers PUBLIC gridscan_pipeline gridscan_sim PRIVATE PkgConfig::ARAVIS)
