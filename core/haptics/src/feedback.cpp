#include "avt/haptics/feedback.h"

#include <cmath>
#include <numbers>

namespace avt::haptics {

Eigen::Vector3d Saturate(const Eigen::Vector3d& f, const Eigen::Vector3d& limit) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    const double v = std::isfinite(f[i]) ? f[i] : 0.0;  // a NaN never reaches the motors
    out[i] = std::fmax(-limit[i], std::fmin(limit[i], v));
  }
  return out;
}

FeedbackForce Eq10(const FeedbackGains& g, const Eigen::Vector3d& e, const Eigen::Vector3d& e_dot,
                   const Eigen::Vector3d& e_ddot) {
  FeedbackForce f;
  f.computed = g.K.cwiseProduct(e) + g.D.cwiseProduct(e_dot) + g.A.cwiseProduct(e_ddot);
  f.applied = Saturate(f.computed, g.max_force);
  return f;
}

const Eigen::Vector3d& FilteredDerivative::Update(const Eigen::Vector3d& x, double dt) {
  if (!started_ || !(dt > 0.0)) {
    started_ = true;
    last_ = x;
    value_.setZero();
    return value_;
  }
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_hz_ * dt);
  value_ += alpha * ((x - last_) / dt - value_);
  last_ = x;
  return value_;
}

}  // namespace avt::haptics
