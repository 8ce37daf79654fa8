cmake_minimum_required(VERSION 3.25)
project(gridscan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GRIDSCAN_WERROR "Treat compiler warnings as errors" OFF)
option(GRIDSCAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRIDSCAN_BENCH_PEERS "Build the benchmark peers (needs PCL, Open3D, OpenCV contrib)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GridscanWarnings)
include(GridscanDependencies)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

enable_testing()

add_subdirectory(pipeline)
add_subdirectory(sim)
add_subdirectory(drivers)
add_subdirectory(clients)
add_subdirectory(tests)
add_subdirectory(bench)
