// A depth camera's calibration in the ABI's terms, for the in-tree depth plugins: the pinhole and
// range into avt_depth_intrinsics_t, a pose into and out of avt_pose_t (quaternion w, x, y, z).
#pragma once

#include <Eigen/Geometry>

#include "avt/abi.h"
#include "avt/vision/depth_camera.h"

namespace avt::plugins {

inline void FillIntrinsics(const vision::CameraIntrinsics& k, avt_depth_intrinsics_t* out) {
  out->struct_size = sizeof *out;
  out->width = static_cast<uint32_t>(k.width);
  out->height = static_cast<uint32_t>(k.height);
  out->fx = k.fx;
  out->fy = k.fy;
  out->cx = k.cx;
  out->cy = k.cy;
  out->min_depth_m = k.min_depth;
  out->max_depth_m = k.max_depth;
}

inline void FillPose(const Eigen::Isometry3d& X, avt_pose_t* out) {
  const Eigen::Quaterniond q(X.linear());
  for (int i = 0; i < 3; ++i) out->position[i] = X.translation()[i];
  out->orientation[0] = q.w();
  out->orientation[1] = q.x();
  out->orientation[2] = q.y();
  out->orientation[3] = q.z();
}

inline Eigen::Isometry3d PoseFrom(const avt_pose_t& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.orientation[0], pose.orientation[1], pose.orientation[2], pose.orientation[3])
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  return X;
}

}  // namespace avt::plugins
