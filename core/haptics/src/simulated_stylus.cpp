#include "avt/haptics/simulated_stylus.h"

#include "avt/haptics/feedback.h"

namespace avt::haptics {

void SimulatedStylus::SetForce(const Eigen::Vector3d& f) { f_ = Saturate(f, m_.max_force); }

void SimulatedStylus::Step(const Eigen::Vector3d& x_hand, const Eigen::Vector3d& v_hand, double dt) {
  const double h = dt / m_.substeps;
  for (int i = 0; i < m_.substeps; ++i) {
    const Eigen::Vector3d f = m_.hand_stiffness * (x_hand - x_) + m_.hand_damping * (v_hand - v_) + f_ -
                              m_.device_damping * v_;
    v_ += h * f / m_.mass;
    x_ += h * v_;
    for (int a = 0; a < 3; ++a) {  // the mechanical end stops
      if (x_[a] < m_.workspace_min[a]) { x_[a] = m_.workspace_min[a]; if (v_[a] < 0) v_[a] = 0; }
      if (x_[a] > m_.workspace_max[a]) { x_[a] = m_.workspace_max[a]; if (v_[a] > 0) v_[a] = 0; }
    }
  }
}

double SimulatedStylus::Energy(const Eigen::Vector3d& x_hand) const {
  return 0.5 * m_.mass * v_.squaredNorm() + 0.5 * m_.hand_stiffness * (x_hand - x_).squaredNorm();
}

}  // namespace avt::haptics
