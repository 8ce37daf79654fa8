# gridscan-simcam: the simulated rig's camera as a GigE Vision device (Aravis fake camera).

# The GenICam description is built in, so the executable carries no data file.
set(simcam_xml ${CMAKE_CURRENT_SOURCE_DIR}/gridscan-simcam.xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${simcam_xml})
file(READ ${simcam_xml} SIMCAM_GENICAM_XML)
configure_file(genicam_xml.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/sim/simcam/genicam_xml.h @ONLY)

file(GLOB simcam_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gridscan-simcam ${simcam_sources})
target_include_directories(gridscan-simcam PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(gridscan-simcam PRIVATE gridscan_drivers gridscan_sim PkgConfig::ARAVIS
                                              CLI11::CLI11)

# What tests that run the simcam link: its path, Aravis's own client's (empty when it is missing,
# and those tests skip), and a build dependency on the executable.
add_library(gridscan_simcam_runtime INTERFACE)
target_compile_definitions(gridscan_simcam_runtime INTERFACE
  GRIDSCAN_SIMCAM_EXECUTABLE="$<TARGET_FILE:gridscan-simcam>"
  GRIDSCAN_ARV_CAMERA_TEST="$<$<BOOL:${ARV_CAMERA_TEST_EXECUTABLE}>:${ARV_CAMERA_TEST_EXECUTABLE}>")
add_dependencies(gridscan_simcam_runtime gridscan-simcam)
