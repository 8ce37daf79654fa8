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

}  // namespace gridscan
