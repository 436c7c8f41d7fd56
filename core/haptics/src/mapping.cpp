#include "avt/haptics/mapping.h"

#include "avt/base/error.h"

namespace avt::haptics {

WorkspaceMapping::WorkspaceMapping(const Eigen::Matrix3d& R_BD, double scale) : R_BD_(R_BD), scale_(scale) {
  if (!(scale > 0.0)) throw ConfigError("", "teleop.scale", "must be > 0");
  if (!(R_BD.transpose() * R_BD).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R_BD.determinant() < 0.0) {
    throw ConfigError("", "teleop.device_rpy", "the device-to-robot rotation is not a rotation");
  }
  s_ = scale_ / zoom_;
}

void WorkspaceMapping::Anchor(const Eigen::Vector3d& a_D, const Eigen::Vector3d& a_B) {
  a_D_ = a_D;
  a_B_ = a_B;
}

void WorkspaceMapping::SetZoom(double zoom, const Eigen::Vector3d& p_D) {
  if (!(zoom > 0.0)) return;
  const Eigen::Vector3d p_B = ToRobot(p_D);
  zoom_ = zoom;
  s_ = scale_ / zoom_;
  Anchor(p_D, p_B);
}

const Eigen::Vector3d& SpeedLimiter::Update(const Eigen::Vector3d& target, double dt) {
  if (!started_) {
    Reset(target);
    return p_;
  }
  const Eigen::Vector3d step = target - p_;
  const double max_step = max_speed_ * factor_ * dt;
  const double n = step.norm();
  p_ = n <= max_step ? target : Eigen::Vector3d(p_ + step * (max_step / n));
  return p_;
}

}  // namespace avt::haptics
