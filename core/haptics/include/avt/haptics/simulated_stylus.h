// A stylus held by a hand, for simulated cells and tests: the device's moving mass and friction,
// the force it renders (saturated at its limit, inside its workspace), and the operator's hand as
// an impedance pulling the stylus towards where the person means it to be.
//
//   m x'' = k_hand (x_hand - x) + b_hand (v_hand - x') + f_device - b_device x'
//
// Integrated with semi-implicit Euler in `substeps` steps per period, the force held constant over
// the period (what a real device does between two servo ticks). The defaults are the Touch's
// (3D Systems' data: 160 x 120 x 70 mm usable workspace; we saturate at the paper's 1 N) and a
// relaxed pen grip (Hajian & Howe 1997 measured fingertip stiffness of a few hundred N/m).
#pragma once

#include <Eigen/Core>

namespace avt::haptics {

struct StylusModel {
  double mass = 0.045;            // kg, apparent at the tip
  double device_damping = 0.05;   // N s/m, friction of the linkage
  double hand_stiffness = 300.0;  // N/m
  double hand_damping = 2.0;      // N s/m
  Eigen::Vector3d max_force = Eigen::Vector3d::Constant(1.0);  // N, per axis
  Eigen::Vector3d workspace_min{-0.080, -0.060, -0.035};      // m, D
  Eigen::Vector3d workspace_max{0.080, 0.060, 0.035};         // m, D
  int substeps = 10;
};

class SimulatedStylus {
 public:
  explicit SimulatedStylus(const StylusModel& model = {}) : m_(model) {}
  void Reset(const Eigen::Vector3d& x) { x_ = x; v_.setZero(); }

  // The device force for the next period (N, D), saturated per axis; NaN is ignored.
  void SetForce(const Eigen::Vector3d& f);
  // Advances dt with the hand at x_hand moving at v_hand.
  void Step(const Eigen::Vector3d& x_hand, const Eigen::Vector3d& v_hand, double dt);

  const Eigen::Vector3d& position() const { return x_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  const Eigen::Vector3d& force() const { return f_; }
  const StylusModel& model() const { return m_; }
  // kinetic energy of the stylus + potential of the hand spring (J)
  double Energy(const Eigen::Vector3d& x_hand) const;

 private:
  StylusModel m_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero(), f_ = Eigen::Vector3d::Zero();
};

}  // namespace avt::haptics
