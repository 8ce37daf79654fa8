// OpenCV's own calibration on the same correspondences: calibrateCamera per device (the bundle
// adjustment's starting point) and stereoCalibrate (a cross-check and the benchmark's peer).
#pragma once

#include <vector>

#include "calib/board_observation.h"
#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/rig_model.h"

namespace gridscan::calib {

enum class Device { kCamera, kProjector };

struct DeviceCalibration {
  CameraIntrinsics intrinsics;
  std::vector<Pose> board_to_device;  // per view
  double rms_px = 0;                  // OpenCV's RMS reprojection error (per point, both axes)
};

// cv::calibrateCamera with the 5-coefficient model on the device's corners of every view.
DeviceCalibration opencvCalibrateDevice(const std::vector<BoardObservation>& views, Device device,
                                        int width, int height);

struct StereoCalibration {
  RigModel rig;
  double rms_px = 0;
};

// calibrateCamera per device, then cv::stereoCalibrate refining both devices' intrinsics and the
// extrinsics together (CALIB_USE_INTRINSIC_GUESS).
StereoCalibration opencvStereoCalibrate(const std::vector<BoardObservation>& views,
                                        int camera_width, int camera_height, int projector_width,
                                        int projector_height);

}  // namespace gridscan::calib
