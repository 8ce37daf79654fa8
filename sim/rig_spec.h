// RigSpec: the simulator's description of a rig. Its geometry is what a RigModel holds (model()
// gives it); besides, it says what the images depend on: the camera's exposure, gain, bit depth and
// noise, the projector's gamma, defocus, levels and brightness, and the ambient light.
// Default-constructed, it is the default rig of default_rig.h. The radiometry and the noise model
// are in docs/simulator.md.
#pragma once

#include <string_view>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/rig_model.h"
#include "sim/default_rig.h"

namespace gridscan::sim {

struct CameraSpec {
  CameraIntrinsics intrinsics = defaultCameraIntrinsics();
  double exposure_us = 10000;
  double gain = 1.0;  // linear; 1 maps the full well to the top of the ADC range
  int bit_depth = 8;  // 8 (Image8) or 12 (Image16, values 0..4095)
  double full_well_e = 10000;
  double read_noise_e = 10;  // standard deviation, electrons
  bool shot_noise = true;
  bool operator==(const CameraSpec&) const = default;
};

struct ProjectorSpec {
  CameraIntrinsics intrinsics = defaultProjectorIntrinsics();
  double gamma = 2.2;          // light = drive^gamma
  double blur_sigma_px = 0.8;  // defocus, a Gaussian in projector pixels
  double black_level = 0.004;  // light at drive 0, relative to full white
  double contrast = 1.0;       // light added between drive 0 and drive 1
  // Electrons per microsecond of exposure at full white, for albedo 1 facing the projector at
  // reference_distance_mm.
  double brightness_e_per_us = 0.9;
  double reference_distance_mm = 400;
  bool operator==(const ProjectorSpec&) const = default;
};

struct RigSpec {
  CameraSpec camera;
  ProjectorSpec projector;
  double ambient_e_per_us = 0.02;  // electrons per microsecond for albedo 1, unshadowed
  Pose camera_to_projector = defaultCameraToProjector();

  // Throws gridscan::Error naming `what` and the field that is out of range.
  void validate(std::string_view what) const;
  // The geometric truth: camera (through CameraModel::shared), projector and extrinsics.
  RigModel model() const;
  // True when the two rigs differ at most in sensor and light settings, not in geometry.
  bool sameGeometry(const RigSpec& other) const;
};

}  // namespace gridscan::sim
