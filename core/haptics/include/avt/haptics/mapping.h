// From the haptic device's workspace D to the robot's B (paper Sections 3.2 and 6).
//
//     p_B = a_B + s R_BD (p_D - a_D),     s = scale / zoom
//
// `scale` maps the device's small workspace (the Touch's 160 x 120 x 70 mm) onto the part of the
// cell the operator works in; zooming in the view by `zoom` scales the motion down by the same
// factor, so that the tool moves as much as the stylus appears to move on the screen. Changing
// the zoom re-anchors the map at the stylus's current position: the reference does not jump.
// Forces go back unscaled (N in B are N on the stylus, rotated by R_BD^T).
//
// The velocity reduction of Section 3.2: the reference the robot gets moves at most
// max_speed x speed_factor (m/s in B) towards the mapped stylus; the operator lowers the factor
// to slow the robot down. The tool's lag then shows in Eq. (10)'s force.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avt::haptics {

class WorkspaceMapping {
 public:
  WorkspaceMapping() = default;
  WorkspaceMapping(const Eigen::Matrix3d& R_BD, double scale);

  // The device point a_D corresponds to the robot point a_B.
  void Anchor(const Eigen::Vector3d& a_D, const Eigen::Vector3d& a_B);
  // New zoom (> 0), keeping the current stylus position p_D where it maps now.
  void SetZoom(double zoom, const Eigen::Vector3d& p_D);

  Eigen::Vector3d ToRobot(const Eigen::Vector3d& p_D) const { return a_B_ + s_ * (R_BD_ * (p_D - a_D_)); }
  Eigen::Vector3d ToDevice(const Eigen::Vector3d& p_B) const { return a_D_ + R_BD_.transpose() * (p_B - a_B_) / s_; }
  Eigen::Vector3d VelocityToRobot(const Eigen::Vector3d& v_D) const { return s_ * (R_BD_ * v_D); }
  Eigen::Vector3d VelocityToDevice(const Eigen::Vector3d& v_B) const { return R_BD_.transpose() * v_B / s_; }
  Eigen::Vector3d ForceToDevice(const Eigen::Vector3d& f_B) const { return R_BD_.transpose() * f_B; }

  double scale() const { return scale_; }
  double zoom() const { return zoom_; }
  double motion_scale() const { return s_; }  // m in B per m at the stylus
  const Eigen::Matrix3d& R_BD() const { return R_BD_; }

 private:
  Eigen::Matrix3d R_BD_ = Eigen::Matrix3d::Identity();
  double scale_ = 1.0, zoom_ = 1.0, s_ = 1.0;
  Eigen::Vector3d a_D_ = Eigen::Vector3d::Zero(), a_B_ = Eigen::Vector3d::Zero();
};

// The velocity reduction: a reference that follows its target at a bounded speed. [rt]
class SpeedLimiter {
 public:
  explicit SpeedLimiter(double max_speed = 0.25) : max_speed_(max_speed) {}
  void Reset(const Eigen::Vector3d& p) { p_ = p; started_ = true; }
  void SetFactor(double factor) { factor_ = factor < 0.0 ? 0.0 : (factor > 1.0 ? 1.0 : factor); }
  double factor() const { return factor_; }
  double max_speed() const { return max_speed_; }
  const Eigen::Vector3d& Update(const Eigen::Vector3d& target, double dt);
  const Eigen::Vector3d& value() const { return p_; }

 private:
  double max_speed_;
  double factor_ = 1.0;
  bool started_ = false;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
};

}  // namespace avt::haptics
