# Benchmarks: each suite is one binary that writes build/bench/<suite>.json (format in DESIGN.md).
# Every suite measures on the simulator's scenes.
if(NOT TARGET gridscan_sim)
  message(STATUS "Embree not found: the benchmarks, which measure on simulated scenes, are not built")
  return()
endif()

add_library(gridscan_bench_report STATIC report.cpp)
target_link_libraries(gridscan_bench_report PUBLIC gridscan_options PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(gridscan_bench_report PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(bench_memory memory/bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report)

# Suite `grid`: the paper's grid algorithms against PCL, Open3D and OpenCV contrib, so only with
# the peers. Each peer lives in its own source file; their headers are SYSTEM so that -Werror
# judges only our code.
if(GRIDSCAN_BENCH_PEERS)
  find_package(PCL 1.12 REQUIRED COMPONENTS common search surface features)
  find_package(Open3D REQUIRED)
  find_library(OPENCV_rgbd_LIBRARY opencv_rgbd REQUIRED)
  add_executable(bench_grid grid/bench_grid.cpp grid/peers_pcl.cpp grid/peers_open3d.cpp
                            grid/peers_opencv.cpp)
  target_include_directories(bench_grid SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(bench_grid PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(bench_grid PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report
                        ${PCL_LIBRARIES} Open3D::Open3D gridscan_opencv ${OPENCV_rgbd_LIBRARY})
endif()

# Suite `merge`: the merge against Open3D's TSDF and screened Poisson, and pairwise ICP against
# Open3D's point-to-plane ICP and OpenCV contrib's rgbd ICPOdometry, so only with the peers; each
# peer in its own source file. The pair, its error measure and the noise are the ICP tests'
# (tests/pipeline/icp_pair.cpp).
if(GRIDSCAN_BENCH_PEERS)
  add_executable(bench_merge merge/bench_merge.cpp merge/merge_rows.cpp merge/merge_methods.cpp
                             merge/merge_views.cpp merge/mesh_accuracy.cpp merge/peers_open3d.cpp
                             merge/peers_opencv.cpp ${PROJECT_SOURCE_DIR}/tests/pipeline/icp_pair.cpp)
  target_link_libraries(bench_merge PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report
                        Open3D::Open3D gridscan_opencv ${OPENCV_rgbd_LIBRARY})
endif()

add_executable(bench_sim sim/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report)

# Suite `decode`: FringeDecoder against the memory floor and a plain scalar decoder built into the
# benchmark, and with the peers also against OpenCV contrib's structured_light (its own source
# file; without the peers that row is absent).
add_executable(bench_decode decode/bench_decode.cpp decode/scalar_decoder.cpp)
target_link_libraries(bench_decode PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report)
if(GRIDSCAN_BENCH_PEERS)
  find_library(OPENCV_structured_light_LIBRARY opencv_structured_light REQUIRED)
  find_library(OPENCV_phase_unwrapping_LIBRARY opencv_phase_unwrapping REQUIRED)
  target_sources(bench_decode PRIVATE decode/peer_opencv_structured_light.cpp)
  target_compile_definitions(bench_decode PRIVATE GRIDSCAN_BENCH_PEERS)
  target_link_libraries(bench_decode PRIVATE gridscan_opencv ${OPENCV_structured_light_LIBRARY}
                        ${OPENCV_phase_unwrapping_LIBRARY})
endif()

# Suite `calib`: the rig calibration's solve against OpenCV's stereoCalibrate.
add_executable(bench_calib calib/bench_calib.cpp ${PROJECT_SOURCE_DIR}/tests/calib/simulated_session.cpp)
target_link_libraries(bench_calib PRIVATE gridscan_calib gridscan_sim gridscan_bench_report)

# What the suites that stream from a gridscan-simcam share (bench/camera/simcam_stream.h: the simcam
# under its address's lock, the Aravis backend free-running from it), and a gridscand set up as
# `make demo` sets it up (bench/daemon/daemon_process.h). They start processes with the tests'
# ChildProcess.
if(TARGET gridscan-simcam)
  add_library(gridscan_bench_simcam STATIC camera/simcam_stream.cpp daemon/daemon_process.cpp
                                           ${PROJECT_SOURCE_DIR}/tests/support/child_process.cpp)
  target_link_libraries(gridscan_bench_simcam PUBLIC gridscan_drivers gridscan_client gridscan_sim
                        gridscan_bench_report PkgConfig::ARAVIS)
  target_compile_definitions(gridscan_bench_simcam PUBLIC
                             GRIDSCAN_BENCH_SIMCAM="$<TARGET_FILE:gridscan-simcam>"
                             GRIDSCAN_BENCH_GRIDSCAND="$<TARGET_FILE:gridscand>")

  # Suite `camera`: the Aravis backend streaming from gridscan-simcam against Aravis's own
  # arv-camera-test-0.8 on the same device.
  add_executable(bench_camera camera/bench_camera.cpp)
  target_link_libraries(bench_camera PRIVATE gridscan_bench_simcam)
  gridscan_link_backends(bench_camera gridscan_camera_aravis)
  if(NOT ARV_CAMERA_TEST_EXECUTABLE)
    set(ARV_CAMERA_TEST_EXECUTABLE "")
  endif()
  target_compile_definitions(bench_camera PRIVATE
                             GRIDSCAN_BENCH_ARV_CAMERA_TEST="${ARV_CAMERA_TEST_EXECUTABLE}")
  add_dependencies(bench_camera gridscan-simcam)

  # Suite `stream`: the daemon's StreamPublisher against a plain ZeroMQ PUB/SUB in one process,
  # then a real gridscand with 8 subscribers (processes of bench_stream itself).
  add_executable(bench_stream stream/bench_stream.cpp)
  target_link_libraries(bench_stream PRIVATE gridscan_bench_simcam gridscan_protocol_server)
  add_dependencies(bench_stream gridscan-simcam gridscand)

  # Suite `scan`: views/s of gridscand from a gridscan-simcam against the camera alone, and the
  # acquisition library's per-pattern times (the simcam's projector is a simulated device).
  add_executable(bench_scan scan/bench_scan.cpp)
  target_link_libraries(bench_scan PRIVATE gridscan_bench_simcam gridscan_acquisition)
  gridscan_link_backends(bench_scan gridscan_camera_aravis gridscan_sim_devices)
  add_dependencies(bench_scan gridscan-simcam gridscand)
else()
  message(STATUS "gridscan-simcam is not built: no bench suites camera, stream and scan")
endif()
