// Pose: a rigid transform (SE3). A Pose named a_to_b maps coordinates in frame a to frame b:
// p_b = R * p_a + t. A patch's pose is camera_to_world.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gridscan {

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // mm

  static Pose identity() { return {}; }
  // Rotation from an axis-angle vector (radians), then translation.
  static Pose fromAxisAngle(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& translation) {
    Pose pose;
    const double angle = axis_angle.norm();
    if (angle > 0) pose.rotation = Eigen::AngleAxisd(angle, axis_angle / angle).toRotationMatrix();
    pose.translation = translation;
    return pose;
  }

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  // (this * other) applies other first.
  Pose operator*(const Pose& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Pose inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {rt, -rt * translation};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
  // True when rotation is orthonormal with determinant +1, to within tolerance.
  bool isRigid(double tolerance = 1e-6) const {
    return (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <
               tolerance &&
           std::abs(rotation.determinant() - 1.0) < tolerance && translation.allFinite();
  }
};

}  // namespace gridscan
