# `gridscan`, the command-line client. Its demo and sim commands are built on the simulator and
# come with GRIDSCAN_WITH_SIMULATOR; without it the program carries no ray tracer. It links every
# camera backend this configuration builds, so that `gridscan devices` lists what they find, and
# every projector backend.
add_executable(
  gridscan main.cpp calibrate_capture.cpp calibrate_command.cpp decode_command.cpp decode_summary.cpp devices_command.cpp
           file_commands.cpp live_scan.cpp merge_stages.cpp patch_export.cpp patch_folder.cpp
           process_command.cpp pull_command.cpp scan_command.cpp status_command.cpp view_chain.cpp
           watch_command.cpp)
target_link_libraries(gridscan PRIVATE gridscan_pipeline gridscan_alignment gridscan_calib gridscan_drivers
                      gridscan_client CLI11::CLI11 nlohmann_json::nlohmann_json)
if(GRIDSCAN_WITH_SIMULATOR)
  target_sources(gridscan PRIVATE demo_command.cpp depth_error.cpp mesh_error.cpp sim_command.cpp)
  target_compile_definitions(gridscan PRIVATE GRIDSCAN_WITH_SIMULATOR)
  target_link_libraries(gridscan PRIVATE gridscan_acquisition gridscan_sim)
  gridscan_link_backends(gridscan gridscan_sim_devices)
endif()

gridscan_link_hardware_backends(gridscan)
