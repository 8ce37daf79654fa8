# gridscan-simcam: a virtual rig's camera as a GigE Vision device (Aravis fake camera), with the
# rig's control port for a simulated projector in another process.

# The GenICam description is built in, so the executable carries no data file.
set(simcam_xml ${CMAKE_CURRENT_SOURCE_DIR}/gridscan-simcam.xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${simcam_xml})
file(READ ${simcam_xml} SIMCAM_GENICAM_XML)
configure_file(genicam_xml.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/tools/simcam/genicam_xml.h
               @ONLY)

file(GLOB simcam_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gridscan-simcam ${simcam_sources})
target_include_directories(gridscan-simcam PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(gridscan-simcam PRIVATE gridscan_sim PkgConfig::ARAVIS CLI11::CLI11)
