// Stability of the rendered contact under sampling and link delay: a time-domain passivity
// observer and controller (Hannaford & Ryu 2002; Ryu, Kwon & Hannaford 2004) at the device port.
//
// The observer integrates the energy the virtual environment (the wall, plus the coupling to the
// remote robot tool, which arrives late over the link) has absorbed from the operator,
//     E(k) = E(k-1) - f(k-1) . (x(k) - x(k-1)),
// f: the force the device held on the stylus over the last period, x: the stylus position. Using
// the displacement over the period the force was held (not f(k) . v(k) T) counts the work of a
// sampled force exactly, and so sees the energy of a chatter at the sampling rate.
// A passive environment keeps E >= 0. When E would go negative — the sampled wall or the delayed
// coupling giving back more than it took — the controller adds a damping force -alpha v with
// alpha = -E / (|v|^2 T), bounded by max_damping, that dissipates exactly the excess. The reserve
// E is capped at max_reserve so that a long stretch of free motion does not bank energy that a
// later instability could spend unseen. The controller predicts this period's work as f . v T.
#pragma once

#include <Eigen/Core>

namespace avt::haptics {

struct PassivityParams {
  double max_damping = 20.0;  // N s/m: the most the controller adds
  double max_reserve = 0.02;  // J
};

class PassivityController {
 public:
  explicit PassivityController(const PassivityParams& params = {}) : params_(params) {}
  void Reset() { energy_ = 0.0; alpha_ = 0.0; dissipated_ = 0.0; started_ = false; last_f_.setZero(); }

  // The force to render instead of `f` (N) with the stylus at `x` (m) moving at `v` (m/s), for a
  // period T (s), before the device's saturation. Call Commit() with what is actually rendered. [rt]
  Eigen::Vector3d Filter(const Eigen::Vector3d& f, const Eigen::Vector3d& x, const Eigen::Vector3d& v, double T);
  void Commit(const Eigen::Vector3d& rendered);

  double energy() const { return energy_; }          // J, the observer
  double damping() const { return alpha_; }          // N s/m, added this period
  double dissipated() const { return dissipated_; }  // J, by the controller so far

 private:
  PassivityParams params_;
  double energy_ = 0.0;
  double alpha_ = 0.0;
  double dissipated_ = 0.0;
  bool started_ = false;
  Eigen::Vector3d last_x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_f_ = Eigen::Vector3d::Zero();
};

}  // namespace avt::haptics
