// The simulated rig: a camera sensor, a projector with its light output, ambient light, and the
// extrinsics. Default-constructed, it is the default rig of default_rig.h. Its geometric part is
// the RigModel a decoder is given as truth.
//
// Radiometry, per camera pixel seeing a surface point of albedo rho (electrons):
//   e = exposure_us * (brightness * L * rho * cos(theta_p) * (reference_distance / r_p)^2
//                      + ambient * rho)
// where L = black_level + contrast * drive^gamma is the projector's light for a drive value in
// [0, 1], blurred over the projector plane by a Gaussian of blur_sigma_px; theta_p is the angle
// between the surface normal and the direction to the projector and r_p the distance to it.
// Shadowed points get only the ambient term. Noise: e + sqrt(e + read_noise^2) * z (shot noise as a
// Gaussian of variance e, z standard normal), clipped at full_well, times
// gain * (2^bit_depth - 1) / full_well DN per electron, clipped to the ADC range and rounded.
#pragma once

#include <string_view>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/rig_model.h"
#include "sim/default_rig.h"

namespace gridscan::sim {

struct SimCamera {
  CameraIntrinsics intrinsics = defaultCameraIntrinsics();
  double exposure_us = 10000;
  double gain = 1.0;  // linear; 1 maps the full well to the top of the ADC range
  int bit_depth = 8;  // 8 (Image8) or 12 (Image16, values 0..4095)
  double full_well_e = 10000;
  double read_noise_e = 10;  // standard deviation, electrons
  bool shot_noise = true;
  bool operator==(const SimCamera&) const = default;
};

struct SimProjector {
  CameraIntrinsics intrinsics = defaultProjectorIntrinsics();
  double gamma = 2.2;          // light = drive^gamma
  double blur_sigma_px = 0.8;  // defocus, a Gaussian in projector pixels
  double black_level = 0.004;  // light at drive 0, relative to full white
  double contrast = 1.0;       // light added between drive 0 and drive 1
  // Electrons per microsecond of exposure at full white, for albedo 1 facing the projector at
  // reference_distance_mm.
  double brightness_e_per_us = 0.9;
  double reference_distance_mm = 400;
  bool operator==(const SimProjector&) const = default;
};

struct Rig {
  SimCamera camera;
  SimProjector projector;
  double ambient_e_per_us = 0.02;  // electrons per microsecond for albedo 1, unshadowed
  Pose camera_to_projector = defaultCameraToProjector();

  // Throws gridscan::Error naming `what` and the field that is out of range.
  void validate(std::string_view what) const;
  // The geometric truth: camera (through CameraModel::shared), projector and extrinsics.
  RigModel model() const;
  // True when the two rigs differ at most in sensor and light settings, not in geometry.
  bool sameGeometry(const Rig& other) const;
};

}  // namespace gridscan::sim
