# The simulated devices: the in-process camera and projector on a virtual rig, and the projector of
# a gridscan-simcam process.
gridscan_backend(gridscan_sim_devices)
target_link_libraries(gridscan_sim_devices PUBLIC gridscan_sim)
