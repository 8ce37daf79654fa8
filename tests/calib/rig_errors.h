// A solved rig's errors against the simulator's truth, each with the standard deviation the
// solve reported: the parameters tests/calib's honesty test checks, and the calibration capture's
// end-to-end test checks the same way (each within 3 of its sigmas).
#pragma once

#include <vector>

#include "pipeline/core/rig_model.h"

namespace gridscan::calib::test {

struct ParameterError {
  const char* name;
  double error, sigma;
};

// `solved` must carry its uncertainty (a rig file of version 2, or a solve's result).
inline std::vector<ParameterError> parameterErrors(const RigModel& solved, const RigModel& truth) {
  const CameraIntrinsics& c = solved.camera->intrinsics();
  const CameraIntrinsics& ct = truth.camera->intrinsics();
  const CameraIntrinsics& p = solved.projector.intrinsics;
  const CameraIntrinsics& pt = truth.projector.intrinsics;
  const RigUncertainty& u = *solved.uncertainty;
  return {
      {"camera fx", c.fx - ct.fx, u.camera.fx},
      {"camera fy", c.fy - ct.fy, u.camera.fy},
      {"camera cx", c.cx - ct.cx, u.camera.cx},
      {"camera cy", c.cy - ct.cy, u.camera.cy},
      {"camera k1", c.distortion.k1 - ct.distortion.k1, u.camera.distortion.k1},
      {"projector fx", p.fx - pt.fx, u.projector.fx},
      {"projector fy", p.fy - pt.fy, u.projector.fy},
      {"projector cx", p.cx - pt.cx, u.projector.cx},
      {"projector cy", p.cy - pt.cy, u.projector.cy},
      {"projector k1", p.distortion.k1 - pt.distortion.k1, u.projector.distortion.k1},
      {"baseline",
       solved.camera_to_projector.translation.norm() - truth.camera_to_projector.translation.norm(),
       u.baseline_mm}};
}

}  // namespace gridscan::calib::test
