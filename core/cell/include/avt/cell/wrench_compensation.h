// Stage 2: the F/T sensor's reading compensated for what the tool itself does to it — its weight
// (the cell's `[tool] mass`), its torque about the sensor when its centre of mass is off the sensor's
// origin (`[tool] com`), and the sensor's bias, estimated while the robot is still at the start
// (`[tool] tare_time`, out of contact) — leaving the surroundings' wrench on the tool, in B.
//
// The torque is about the sensor's origin. Allocates nothing.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avt::cell {

struct WrenchCompensationParams {
  double mass = 0.0;                              // kg beyond the sensor
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // m, in the sensor frame S
  double tare_time = 0.5;                         // s: the bias is the mean until then
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // m/s^2, in B
};

struct CompensatedWrench {
  bool valid = false;  // tared, and a valid reading has arrived since
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();   // N: the surroundings' force on the tool
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();  // N m, about the sensor's origin
};

class WrenchCompensation {
 public:
  explicit WrenchCompensation(const WrenchCompensationParams& params) : p_(params) {}

  // A valid reading (in S) at time t with the sensor at R_BS. Before tare_time it only feeds the
  // bias estimate and returns false; after, it updates the compensated wrench and returns true.
  bool Update(double t, const Eigen::Vector3d& force_S, const Eigen::Vector3d& torque_S, const Eigen::Matrix3d& R_BS);
  const CompensatedWrench& output() const { return out_; }
  bool tared() const { return tared_; }
  const Eigen::Vector3d& force_bias() const { return force_bias_; }
  const Eigen::Vector3d& torque_bias() const { return torque_bias_; }

 private:
  WrenchCompensationParams p_;
  Eigen::Vector3d force_bias_ = Eigen::Vector3d::Zero(), torque_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero(), torque_sum_ = Eigen::Vector3d::Zero();
  int samples_ = 0;
  bool tared_ = false;
  CompensatedWrench out_;
};

}  // namespace avt::cell
