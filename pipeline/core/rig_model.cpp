#include "pipeline/core/rig_model.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan {

void RigModel::validate(std::string_view what) const {
  const std::string name(what);
  if (!camera) throw Error(name + ": the rig has no camera model");
  projector.intrinsics.validate(name + ": projector");
  if (!camera_to_projector.isRigid())
    throw Error(name +
                ": camera_to_projector is not a rigid transform (rotation must be "
                "orthonormal with determinant +1, translation finite)");
}

void RigModel::requireCameraSize(int width, int height, std::string_view what) const {
  validate(what);
  const std::string name(what);
  if (camera->width() != width)
    throw Error(name + ": field \"camera.width\": " + std::to_string(camera->width()) +
                " does not match the camera's " + std::to_string(width) + " pixels");
  if (camera->height() != height)
    throw Error(name + ": field \"camera.height\": " + std::to_string(camera->height()) +
                " does not match the camera's " + std::to_string(height) + " pixels");
}

}  // namespace gridscan
