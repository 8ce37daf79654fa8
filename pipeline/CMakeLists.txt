# The heart of gridscan: core types, formats and algorithms. No hardware, nothing from other folders.
file(GLOB_RECURSE pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gridscan_pipeline STATIC ${pipeline_sources})
target_include_directories(gridscan_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gridscan_pipeline
  PUBLIC Eigen3::Eigen gridscan_options
  PRIVATE PkgConfig::ZSTD ZLIB::ZLIB nlohmann_json::nlohmann_json gridscan_opencv)
