// Scenario faults (docs/SCENARIOS.md, `[[fault]]`) injected between a stream and its consumer:
// each stage passes its reading through the injector, which changes it while a fault of that
// stream is active. The pipeline has no fault branches of its own; without faults every call is a
// pass-through. Allocates nothing.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "avt/cell/link.h"
#include "avt/config/scenario_config.h"

namespace avt::cell {

class FaultInjector {
 public:
  explicit FaultInjector(const std::vector<config::Fault>* faults = nullptr) : faults_(faults) {}

  // The faults active at `t`: once per base period, before the streams pass.
  void Begin(double t);
  bool active(config::Fault::Kind kind) const { return (active_ >> static_cast<unsigned>(kind)) & 1u; }

  // {d, n}: a dropout takes the sample away (`present` false), NaN replaces it.
  void Vision(bool* present, double* d, Eigen::Vector3d* n) const;
  // The F/T sensor reads NaN: the sample arrives (`read`) but is not valid.
  void Wrench(bool* valid) const;
  // A force spike (N, B) on the compensated reading: a collision.
  void Contact(Eigen::Vector3d* contact_B) const;
  // The stylus stops answering.
  void Haptic(bool* valid) const;
  // The operator's hand lets go of the deadman.
  void Deadman(bool* deadman) const;
  // The operator link drops what is sent.
  bool DropsCommands() const { return active(config::Fault::Kind::kOperatorLinkLost); }

 private:
  const std::vector<config::Fault>* faults_;
  uint32_t active_ = 0;
  Eigen::Vector3d spike_ = Eigen::Vector3d::Zero();
};

// A Link with the operator-link fault in it: commands sent while it is active are lost.
class FaultyLink final : public Link {
 public:
  FaultyLink(Link* inner, const FaultInjector* faults) : inner_(inner), faults_(faults) {}
  void SendCommand(double now_s, const OperatorCommand& command) override {
    if (!faults_->DropsCommands()) inner_->SendCommand(now_s, command);
  }
  bool ReceiveCommand(double now_s, OperatorCommand* command) override { return inner_->ReceiveCommand(now_s, command); }
  void SendFeedback(double now_s, const CellFeedback& feedback) override { inner_->SendFeedback(now_s, feedback); }
  bool ReceiveFeedback(double now_s, CellFeedback* feedback) override { return inner_->ReceiveFeedback(now_s, feedback); }

 private:
  Link* inner_;
  const FaultInjector* faults_;
};

}  // namespace avt::cell
