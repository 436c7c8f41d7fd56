// Roll/pitch/yaw, the orientation part of the pose p of Eq. (1).
//
// Convention (the paper does not state one; this is the URDF/ROS one an integrator expects):
// R = Rz(yaw) * Ry(pitch) * Rx(roll), angles in rad. The representation is singular at
// pitch = ±pi/2, where roll and yaw are not separable.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avt::kinematics {

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy);

// Roll and yaw in (-pi, pi], pitch in [-pi/2, pi/2].
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

// E(rpy) such that the angular velocity is w = E * d(rpy)/dt. det(E) = cos(pitch).
Eigen::Matrix3d RpyRateMatrix(const Eigen::Vector3d& rpy);

// dE/dt for the rates rpy_dot.
Eigen::Matrix3d RpyRateMatrixDerivative(const Eigen::Vector3d& rpy, const Eigen::Vector3d& rpy_dot);

// Eq. (1): p = [x y z roll pitch yaw] of a pose.
Eigen::Matrix<double, 6, 1> PoseVector(const Eigen::Isometry3d& X);

// The inverse of PoseVector.
Eigen::Isometry3d PoseFromVector(const Eigen::Matrix<double, 6, 1>& p);

}  // namespace avt::kinematics
