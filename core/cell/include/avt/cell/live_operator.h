// The desktop stand-in for the stylus: a person at the keyboard, mouse or gamepad moves the
// simulated hand that holds the simulated Touch (org.avteleop.sim.haptic, through
// avt.sim-operator/1), presses the deadman, zooms, slows the robot, aborts. The GUI thread writes
// these; the cell's thread reads them every period. Lock-free: plain atomics, each value on its own.
#pragma once

#include <atomic>

#include <Eigen/Core>

namespace avt::cell {

struct LiveOperator {
  // where the hand means the stylus to be (m, B), relative to the tool's start (so that the cell
  // starts with the stylus on the tool)
  std::atomic<double> dx{0.0}, dy{0.0}, dz{0.0};
  std::atomic<bool> deadman{false};
  std::atomic<double> zoom{1.0};          // the view's zoom: the motion scale follows it
  std::atomic<double> speed_factor{1.0};  // the velocity reduction, (0, 1]
  std::atomic<bool> abort{false};         // latched by the GUI's abort button
  std::atomic<bool> reset{false};         // the operator acknowledges an abort
  std::atomic<bool> stop{false};          // end the run (the window closed)
  std::atomic<bool> reregister{false};    // register the workpiece again (the GUI's button)

  Eigen::Vector3d Offset() const { return {dx.load(), dy.load(), dz.load()}; }
};

}  // namespace avt::cell
