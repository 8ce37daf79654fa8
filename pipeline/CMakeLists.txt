# The heart of gridscan: core types, formats and algorithms. No hardware, nothing from other folders.
file(GLOB_RECURSE pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The pose graph and the N-view alignment on it need Ceres, which the pipeline-only cross build
# does not have: they are gridscan_alignment, below.
set(alignment_sources ${CMAKE_CURRENT_SOURCE_DIR}/registration/pose_graph.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/registration/view_alignment.cpp)
list(REMOVE_ITEM pipeline_sources ${alignment_sources})
add_library(gridscan_pipeline STATIC ${pipeline_sources})
target_include_directories(gridscan_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gridscan_pipeline
  PUBLIC Eigen3::Eigen gridscan_options
  PRIVATE PkgConfig::ZSTD PkgConfig::LIBDEFLATE nlohmann_json::nlohmann_json gridscan_opencv hwy::hwy)
if(NOT GRIDSCAN_PIPELINE_ONLY)
  add_library(gridscan_alignment STATIC ${alignment_sources})
  target_link_libraries(gridscan_alignment PUBLIC gridscan_pipeline PRIVATE Ceres::ceres)
endif()

# The decoder's row loops hold conditionals and square roots: without the first two flags GCC
# keeps them scalar (a select of a trapping operation, or sqrt setting errno, cannot run
# unconditionally). A phase loop reads N frame rows through loaded pointers and writes four rows;
# GCC cannot prove them apart and checks each pair at run time, 32 pairs for N = 8, beyond its
# default limit of 10, past which it gives up vectorising. -Wno-psabi: the kernel's vector values
# (decode/internal/hwy_floats-inl.h, 64 bytes on AVX-512) pass between always-inlined functions
# only, so no ABI is crossed; GCC reports some of them at the end of the file, past the pragmas.
set(decode_flags
  -fno-trapping-math -fno-math-errno --param=vect-max-version-for-alias-checks=64 -Wno-psabi)
file(GLOB_RECURSE decode_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/decode/*.cpp)
set_source_files_properties(${decode_sources} PROPERTIES COMPILE_OPTIONS "${decode_flags}")

# The sanitizers' instrumentation of the kernel's always-inline vector code, built once per Highway
# target, is out of GCC 12's reach: with ASan alone the file had not compiled after 39 minutes of
# CPU (144 s in release), and UBSan takes minutes more. So the asan build compiles the kernel
# without either: ASan does not check the kernel's own loads and stores, only the rest of the
# decoder's use of the same buffers, and DecodeKernel ties the kernel's output to the row passes',
# which are sanitized. A source property, so that the flag comes after gridscan_options' -fsanitize.
if(GRIDSCAN_SANITIZE)
  set_source_files_properties(decode/internal/decode_kernel.cpp
                              PROPERTIES COMPILE_OPTIONS "${decode_flags};-fno-sanitize=all")
endif()

# Highway builds by default no target below the compiler's baseline. On aarch64 the baseline is
# NEON, so without this the kernel would have no scalar fallback there, which
# DecodeOptions::target and the tests force; on x86-64 the baseline (SSE2) is below every target
# and the fallback is built anyway.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set_property(SOURCE decode/internal/decode_kernel.cpp APPEND
               PROPERTY COMPILE_DEFINITIONS HWY_COMPILE_ALL_ATTAINABLE)
endif()
