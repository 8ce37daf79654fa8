# The heart of gridscan: core types, formats and algorithms. No hardware, nothing from other folders.
file(GLOB_RECURSE pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER pipeline_sources EXCLUDE REGEX "/decode/internal/fused_heterodyne_kernel\\.cpp$")
add_library(gridscan_pipeline STATIC ${pipeline_sources})
target_include_directories(gridscan_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gridscan_pipeline
  PUBLIC Eigen3::Eigen gridscan_options
  PRIVATE PkgConfig::ZSTD ZLIB::ZLIB nlohmann_json::nlohmann_json gridscan_opencv)

# The decoder's row loops hold conditionals and square roots: without the first two flags GCC
# keeps them scalar (a select of a trapping operation, or sqrt setting errno, cannot run
# unconditionally). A phase loop reads N frame rows through loaded pointers and writes four rows;
# GCC cannot prove them apart and checks each pair at run time, 32 pairs for N = 8, beyond its
# default limit of 10, past which it gives up vectorising. -Wno-psabi: the fused kernel's 64-byte
# vector values (decode/internal/simd.h) pass between always-inlined functions only, so no ABI is
# crossed; GCC reports some of them at the end of the file, past the headers' own pragmas.
set(decode_flags
  -fno-trapping-math -fno-math-errno --param=vect-max-version-for-alias-checks=64 -Wno-psabi)
file(GLOB_RECURSE decode_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/decode/*.cpp)
list(FILTER decode_sources EXCLUDE REGEX "/decode/internal/fused_heterodyne_kernel\\.cpp$")
set_source_files_properties(${decode_sources} PROPERTIES COMPILE_OPTIONS "${decode_flags}")

# The fused decode kernel, built for x86-64-v4 (AVX-512) alone; the decoder uses it when the CPU
# has AVX-512 and its row passes otherwise (docs/decoding.md says why).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_library(gridscan_fused_kernel OBJECT decode/internal/fused_heterodyne_kernel.cpp)
  set_target_properties(gridscan_fused_kernel PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(gridscan_fused_kernel PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(gridscan_fused_kernel PRIVATE Eigen3::Eigen gridscan_options)
  target_compile_options(gridscan_fused_kernel PRIVATE ${decode_flags} -march=x86-64-v4)
  target_compile_definitions(gridscan_pipeline PRIVATE GRIDSCAN_FUSED_KERNEL)
  target_sources(gridscan_pipeline PRIVATE $<TARGET_OBJECTS:gridscan_fused_kernel>)
  # UBSan's instrumentation of the kernel's always-inline vector code takes GCC 12 over six minutes
  # of the asan build (a fifth of `make test`); with ASan alone the file takes under one. UBSan has
  # little to check there besides loop indices; ASan still guards its loads and stores, and
  # DecodeFused ties its output to the row passes', which keep both. A source property, so that
  # the flag comes after gridscan_options' -fsanitize.
  if(GRIDSCAN_SANITIZE)
    set_source_files_properties(decode/internal/fused_heterodyne_kernel.cpp
                                PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined)
  endif()
endif()
