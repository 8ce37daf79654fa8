# The acquisition library: a pattern sequence on a projector and a camera, then frames, a FrameSet
# and a patch. The daemon, gridscan demo and calibration capture take this one path.
file(GLOB acquisition_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gridscan_acquisition STATIC ${acquisition_sources})
target_link_libraries(gridscan_acquisition PUBLIC gridscan_drivers gridscan_pipeline)
