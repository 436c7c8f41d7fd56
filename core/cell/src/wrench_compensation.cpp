#include "avt/cell/wrench_compensation.h"

namespace avt::cell {

bool WrenchCompensation::Update(double t, const Eigen::Vector3d& force_S, const Eigen::Vector3d& torque_S,
                                const Eigen::Matrix3d& R_BS) {
  // the tool's own load on the sensor, in S: its weight at its centre of mass
  const Eigen::Vector3d weight_S = R_BS.transpose() * (p_.mass * p_.gravity);
  const Eigen::Vector3d weight_torque_S = p_.com.cross(weight_S);
  if (!tared_) {
    force_sum_ += force_S - weight_S;
    torque_sum_ += torque_S - weight_torque_S;
    ++samples_;
    if (t >= p_.tare_time) {
      force_bias_ = force_sum_ / samples_;
      torque_bias_ = torque_sum_ / samples_;
      tared_ = true;
    }
    return false;
  }
  out_.force_B = R_BS * (force_S - force_bias_ - weight_S);
  out_.torque_B = R_BS * (torque_S - torque_bias_ - weight_torque_S);
  out_.valid = true;
  return true;
}

}  // namespace avt::cell
