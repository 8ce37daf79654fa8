# Estimating the rig model: board detection, projector corners from the decoded phase, the Ceres
# bundle adjustment with covariance. It links Ceres, as gridscan_alignment (pipeline/) does.
file(GLOB calib_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gridscan_calib STATIC ${calib_sources})
target_link_libraries(gridscan_calib PUBLIC gridscan_pipeline PRIVATE gridscan_opencv Ceres::ceres)
