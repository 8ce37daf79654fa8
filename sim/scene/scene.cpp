#include "sim/scene/scene.h"

#include "pipeline/core/error.h"

namespace gridscan::sim {

const Pose& Scene::view(int index) const {
  if (index < 0 || index >= int(views.size()))
    throw Error("scene \"" + name + "\": view " + std::to_string(index) + " is outside 0.." +
                std::to_string(int(views.size()) - 1));
  return views[std::size_t(index)];
}

}  // namespace gridscan::sim
