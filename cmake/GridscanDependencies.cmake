# Every third-party dependency is found here, once. scripts/install-deps installs them. The
# required ones first; the optional ones each make an option default to ON where they are found.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# libdeflate: the .gsp CRC-32 (pipeline/io/checksum.cpp), with PCLMUL/ARMv8 CRC paths chosen at run
# time; zlib 1.2.13's crc32 ran at a quarter of its speed on the stream's patches.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# Highway: the decoder's SIMD kernel, one source for every target (pipeline/decode).
find_package(hwy 1.0 REQUIRED)
# Debian ships OpenCV's CMake config only with libopencv-dev, which drags in contrib (a benchmark
# peer). So the modules we use are found one by one.
function(gridscan_find_opencv)
  find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  add_library(gridscan_opencv INTERFACE)
  target_include_directories(gridscan_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
  foreach(module ${ARGN})
    find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
    target_link_libraries(gridscan_opencv INTERFACE ${OPENCV_${module}_LIBRARY})
  endforeach()
endfunction()

# The pipeline-only build (GRIDSCAN_PIPELINE_ONLY: the arm64 cross build) builds no layer above
# pipeline/ and sim/ and needs none of their libraries; of OpenCV it links core alone. Debian's
# arm64 libopencv-imgcodecs needs libgdal32, which cannot be installed beside the amd64 one (it is
# not Multi-Arch: same), so the PNG codec (pipeline/io/png_image.cpp) is compiled but cannot be
# linked there; the tests that build links (tests/CMakeLists.txt) use no PNG.
if(GRIDSCAN_PIPELINE_ONLY)
  gridscan_find_opencv(core)
else()
  find_package(CLI11 REQUIRED)
  gridscan_find_opencv(core imgproc imgcodecs calib3d)
  # gridscand: its config (toml11, header-only), its protocol (libzmq with the cppzmq headers) and
  # sd_notify (libsystemd).
  find_path(TOML11_INCLUDE_DIR toml.hpp REQUIRED)
  pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
  find_path(CPPZMQ_INCLUDE_DIR zmq.hpp REQUIRED)
  pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

  # Ceres: calib/'s bundle adjustment and covariance, and gridscan_alignment's pose graph
  # (pipeline/CMakeLists.txt); nothing else links it.
  find_package(Ceres 2.1 REQUIRED)
endif()

if(GRIDSCAN_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# Embree: the simulator's ray tracer. Without it there is no simulator, so neither the programs
# built on it nor the tests, which measure against its truth.
find_package(embree 3.13 QUIET)

# Aravis 0.8: the GigE/USB3 Vision client (drivers/camera/aravis) and the fake GigE camera that
# gridscan-simcam is built on. Its headers and glib's come in as SYSTEM through the imported target.
pkg_check_modules(ARAVIS QUIET IMPORTED_TARGET aravis-0.8)
# Aravis's own client (aravis-tools), which the simcam tests point at gridscan-simcam.
find_program(ARV_CAMERA_TEST_EXECUTABLE arv-camera-test-0.8)
# Aravis's own fake GigE Vision camera (aravis-tools), a device with another GenICam description.
find_program(ARV_FAKE_GV_CAMERA_EXECUTABLE arv-fake-gv-camera-0.8)

# libgpiod 1.6: the GPIO projector backend (drivers/projector/gpio).
pkg_check_modules(GPIOD QUIET IMPORTED_TARGET libgpiod)

# libusb-1.0: the DLPC350 projector backend (drivers/projector/dlpc350).
pkg_check_modules(LIBUSB QUIET IMPORTED_TARGET libusb-1.0)

# V4L2 (drivers/camera/v4l2) needs only the kernel's user-space headers, which every Linux has.
include(CheckIncludeFile)
check_include_file(linux/videodev2.h GRIDSCAN_HAVE_VIDEODEV2)

# An option for an optional part, ON by default where its library is found; asked for without
# the library, the configure stops and says what is missing.
# `found` is the name of the variable that says whether the library was found.
function(gridscan_optional_feature option description found what)
  option(${option} "${description}" ${${found}})
  if(${option} AND NOT ${found})
    message(FATAL_ERROR "${option} is ON but ${what} was not found (scripts/install-deps installs "
                        "it; or configure with -D${option}=OFF)")
  endif()
endfunction()
