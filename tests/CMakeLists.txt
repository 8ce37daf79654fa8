# One GoogleTest binary per folder under test; its ctest label is the folder (ctest -L sim).
include(GoogleTest)

function(gridscan_test_suite name label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GRIDSCAN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    GRIDSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

gridscan_test_suite(test_pipeline pipeline gridscan_pipeline gridscan_opencv gridscan_sim nlohmann_json::nlohmann_json)
gridscan_test_suite(test_sim sim gridscan_sim)
gridscan_test_suite(test_drivers drivers gridscan_drivers gridscan_simcam_runtime)
gridscan_test_suite(test_clients clients gridscan_pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(test_clients PRIVATE GRIDSCAN_CLI_BINARY="$<TARGET_FILE:gridscan>")
add_dependencies(test_clients gridscan)
