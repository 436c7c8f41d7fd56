// Poses across the plugin ABI: avt_pose_t (position in m, unit quaternion w, x, y, z) and Eigen's
// isometries, both ways. One place for the convention, for the host and the in-tree plugins.
#pragma once

#include <Eigen/Geometry>

#include "avt/abi/types.h"

namespace avt::geometry {

inline Eigen::Isometry3d FromAbiPose(const avt_pose_t& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.orientation[0], pose.orientation[1], pose.orientation[2], pose.orientation[3])
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  return X;
}

inline avt_pose_t ToAbiPose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  avt_pose_t pose{};
  for (int i = 0; i < 3; ++i) pose.position[i] = X.translation()[i];
  pose.orientation[0] = q.w();
  pose.orientation[1] = q.x();
  pose.orientation[2] = q.y();
  pose.orientation[3] = q.z();
  return pose;
}

}  // namespace avt::geometry
