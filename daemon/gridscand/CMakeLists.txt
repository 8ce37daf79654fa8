# gridscand: the config, the store, the devices, the scan engine and the protocol server in one
# program. It links the simulated devices where the build has them (the embedded default is the
# simulated rig) and every hardware backend the build has.
add_executable(gridscand main.cpp notifier.cpp rig.cpp scan_engine.cpp)
target_link_libraries(gridscand PRIVATE gridscan_acquisition gridscan_protocol_server
                      gridscan_daemon_config gridscan_patch_store PkgConfig::SYSTEMD CLI11::CLI11)
if(GRIDSCAN_WITH_SIMULATOR)
  gridscan_link_backends(gridscand gridscan_sim_devices)
endif()
gridscan_link_hardware_backends(gridscand)
