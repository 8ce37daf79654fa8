// Camera poses for views: look-at, and turntable sets of known poses around a subject.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "pipeline/core/pose.h"

namespace gridscan::sim {

// camera_to_world of a camera at `eye` looking at `target`, image up along `up` (camera y down).
Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

// n views: `first` turned about the line through `centre` along `axis` by 2 pi i / n, as if the
// subject stood on a turntable.
std::vector<Pose> turntable(const Pose& first, const Eigen::Vector3d& centre,
                            const Eigen::Vector3d& axis, int n);
// n views spread evenly over `arc` radians, centred on `first` (n = 1 gives `first`).
std::vector<Pose> arcViews(const Pose& first, const Eigen::Vector3d& centre,
                           const Eigen::Vector3d& axis, int n, double arc);

}  // namespace gridscan::sim
