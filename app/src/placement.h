// A config placement (xyz, roll/pitch/yaw) as a pose.
#pragma once

#include <Eigen/Geometry>

#include "avt/config/cell_config.h"
#include "avt/kinematics/rpy.h"

namespace avt::app {

inline Eigen::Isometry3d ToIsometry(const config::Placement& placement) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = kinematics::RotationFromRpy(Eigen::Vector3d(placement.rpy[0], placement.rpy[1], placement.rpy[2]));
  X.translation() = Eigen::Vector3d(placement.xyz[0], placement.xyz[1], placement.xyz[2]);
  return X;
}

}  // namespace avt::app
