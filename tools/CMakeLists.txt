# gridscan-simcam serves a virtual rig's camera through Aravis's fake GigE Vision camera.
if(GRIDSCAN_WITH_SIMULATOR AND GRIDSCAN_WITH_ARAVIS)
  add_subdirectory(simcam)
endif()
