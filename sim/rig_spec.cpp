#include "sim/rig_spec.h"

#include <cmath>
#include <string>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan::sim {
namespace {

// Throws "<what>: <field> = <value> is outside <lo>..<hi>" unless lo <= value <= hi.
void require(const std::string& what, const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    throw Error(what + ": " + field + " = " + formatNumber(value) + " is outside " +
                formatNumber(lo) + ".." + formatNumber(hi));
}

}  // namespace

void RigSpec::validate(std::string_view what) const {
  const std::string name(what);
  camera.intrinsics.validate(name + ": camera");
  projector.intrinsics.validate(name + ": projector");
  require(name, "camera.exposure_us", camera.exposure_us, 1e-3, 1e8);
  require(name, "camera.gain", camera.gain, 1e-3, 1e3);
  if (camera.bit_depth != 8 && camera.bit_depth != 12)
    throw Error(name + ": camera.bit_depth = " + std::to_string(camera.bit_depth) +
                " is not 8 or 12");
  require(name, "camera.full_well_e", camera.full_well_e, 1, 1e7);
  require(name, "camera.read_noise_e", camera.read_noise_e, 0, 1e4);
  require(name, "projector.gamma", projector.gamma, 0.2, 5);
  require(name, "projector.blur_sigma_px", projector.blur_sigma_px, 0, 20);
  require(name, "projector.black_level", projector.black_level, 0, 1);
  require(name, "projector.contrast", projector.contrast, 0, 1);
  require(name, "projector.brightness_e_per_us", projector.brightness_e_per_us, 0, 1e6);
  require(name, "projector.reference_distance_mm", projector.reference_distance_mm, 1e-3, 1e6);
  require(name, "ambient_e_per_us", ambient_e_per_us, 0, 1e6);
  if (!camera_to_projector.isRigid())
    throw Error(name + ": camera_to_projector is not a rigid transform");
}

RigModel RigSpec::model() const {
  return {CameraModel::shared(camera.intrinsics), {projector.intrinsics}, camera_to_projector, {}};
}

bool RigSpec::sameGeometry(const RigSpec& other) const {
  return camera.intrinsics == other.camera.intrinsics &&
         projector.intrinsics == other.projector.intrinsics &&
         camera_to_projector.rotation == other.camera_to_projector.rotation &&
         camera_to_projector.translation == other.camera_to_projector.translation;
}

}  // namespace gridscan::sim
