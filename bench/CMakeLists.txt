# Benchmarks: each suite is one binary that writes build/bench/<suite>.json (format in DESIGN.md).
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

add_executable(bench_sim sim/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE gridscan_pipeline gridscan_sim gridscan_bench_report)
