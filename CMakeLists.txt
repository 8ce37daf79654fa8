cmake_minimum_required(VERSION 3.25)
project(gridscan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GRIDSCAN_WERROR "Treat compiler warnings as errors" OFF)
option(GRIDSCAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRIDSCAN_BUILD_TESTS "Build the tests" ON)
option(GRIDSCAN_BENCH_PEERS "Build the benchmark peers (needs PCL, Open3D, OpenCV contrib)" OFF)
# A cross build's subset (the arm64 preset): the layers that need no device and no daemon library.
option(GRIDSCAN_PIPELINE_ONLY
       "Build only pipeline/, the simulator library and their tests (the arm64 cross build)" OFF)

# A compiler cache where there is one: the presets build the same sources several times. Paths
# under the source tree are hashed relative to it, and so is the build directory of a build with
# debug information (CCACHE_NOHASHDIR), so that another clone of the tree (CI's) is served too; the
# debug information of a served object then names the build directory that compiled it first.
find_program(GRIDSCAN_CCACHE ccache)
find_program(GRIDSCAN_ENV env)
if(GRIDSCAN_CCACHE AND GRIDSCAN_ENV)
  set(launcher ${GRIDSCAN_ENV} CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
               ${GRIDSCAN_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GridscanWarnings)
include(GridscanDependencies)
include(GridscanBackends)

# What is built on the simulator beyond its library: the simulated devices, gridscan-simcam, and
# gridscan's demo and sim commands. A rig's build can leave them out, and its programs then carry
# no ray tracer. The library itself is built wherever Embree is, for the tests and benchmarks.
gridscan_optional_feature(GRIDSCAN_WITH_SIMULATOR
  "Build the simulated devices, gridscan-simcam and gridscan's demo and sim commands"
  embree_FOUND "Embree 3 (libembree-dev)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

enable_testing()

# Bottom to top, as docs/architecture.md lays out the layers.
add_subdirectory(pipeline)
if(embree_FOUND)
  add_subdirectory(sim)
endif()
if(GRIDSCAN_PIPELINE_ONLY)
  if(GRIDSCAN_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
  return()
endif()
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(clients)
add_subdirectory(tools)
add_subdirectory(systemd)
if(GRIDSCAN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
