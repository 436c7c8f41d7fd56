#include "avt/kinematics/rpy.h"

#include <cmath>

namespace avt::kinematics {

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  // cos(pitch) >= 0 on this branch, and R's first column is a unit vector: cos(pitch) is the
  // length of its x-y part
  const double cp = std::sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  if (cp > 1e-9) {
    return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
  }
  // gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw
  return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
}

Eigen::Matrix3d RpyRateMatrix(const Eigen::Vector3d& rpy) {
  const double cb = std::cos(rpy.y()), sb = std::sin(rpy.y());
  const double cg = std::cos(rpy.z()), sg = std::sin(rpy.z());
  Eigen::Matrix3d E;
  // columns: the world-frame axes of the roll, pitch and yaw rotations
  E << cg * cb, -sg, 0.0,
       sg * cb,  cg, 0.0,
      -sb,      0.0, 1.0;
  return E;
}

Eigen::Matrix3d RpyRateMatrixDerivative(const Eigen::Vector3d& rpy, const Eigen::Vector3d& rpy_dot) {
  const double cb = std::cos(rpy.y()), sb = std::sin(rpy.y());
  const double cg = std::cos(rpy.z()), sg = std::sin(rpy.z());
  const double db = rpy_dot.y(), dg = rpy_dot.z();
  Eigen::Matrix3d Ed;
  Ed << -sg * cb * dg - cg * sb * db, -cg * dg, 0.0,
         cg * cb * dg - sg * sb * db, -sg * dg, 0.0,
        -cb * db,                      0.0,     0.0;
  return Ed;
}

Eigen::Matrix<double, 6, 1> PoseVector(const Eigen::Isometry3d& X) {
  Eigen::Matrix<double, 6, 1> p;
  p.head<3>() = X.translation();
  p.tail<3>() = RpyFromRotation(X.linear());
  return p;
}

Eigen::Isometry3d PoseFromVector(const Eigen::Matrix<double, 6, 1>& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationFromRpy(p.tail<3>());
  X.translation() = p.head<3>();
  return X;
}

}  // namespace avt::kinematics
