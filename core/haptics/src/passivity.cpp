#include "avt/haptics/passivity.h"

#include <algorithm>

namespace avt::haptics {

Eigen::Vector3d PassivityController::Filter(const Eigen::Vector3d& f, const Eigen::Vector3d& x,
                                            const Eigen::Vector3d& v, double T) {
  // the observer: the work the held force did on the stylus over the last period
  if (started_) energy_ = std::min(params_.max_reserve, energy_ - last_f_.dot(x - last_x_));
  started_ = true;
  last_x_ = x;
  // the controller: damp this period's predicted excess
  alpha_ = 0.0;
  const double v2 = v.squaredNorm();
  const double predicted = energy_ - f.dot(v) * T;
  if (predicted < 0.0 && v2 > 1e-12) alpha_ = std::min(params_.max_damping, -predicted / (v2 * T));
  dissipated_ += alpha_ * v2 * T;
  return f - alpha_ * v;
}

void PassivityController::Commit(const Eigen::Vector3d& rendered) {
  last_f_ = rendered;
}

}  // namespace avt::haptics
