#include "avt/cell/fault_injector.h"

#include <limits>

namespace avt::cell {

void FaultInjector::Begin(double t) {
  active_ = 0;
  spike_.setZero();
  if (!faults_) return;
  bool spike = false;
  for (const auto& f : *faults_) {
    if (t < f.start || t >= f.start + f.duration) continue;
    active_ |= 1u << static_cast<unsigned>(f.kind);
    // the first active spike in the file's order, as scenarios have always been read
    if (f.kind == config::Fault::Kind::kForceSpike && !spike) {
      spike_ = {f.force[0], f.force[1], f.force[2]};
      spike = true;
    }
  }
}

void FaultInjector::Vision(bool* present, double* d, Eigen::Vector3d* n) const {
  if (active(config::Fault::Kind::kVisionNaN)) {
    *d = std::numeric_limits<double>::quiet_NaN();
    n->setConstant(std::numeric_limits<double>::quiet_NaN());
  } else if (active(config::Fault::Kind::kVisionDropout)) {
    *present = false;
  }
}

void FaultInjector::Wrench(bool* valid) const {
  if (active(config::Fault::Kind::kWrenchNaN)) *valid = false;
}

void FaultInjector::Contact(Eigen::Vector3d* contact_B) const {
  if (active(config::Fault::Kind::kForceSpike)) *contact_B += spike_;
}

void FaultInjector::Haptic(bool* valid) const {
  if (active(config::Fault::Kind::kHapticDropout)) *valid = false;
}

void FaultInjector::Deadman(bool* deadman) const {
  if (active(config::Fault::Kind::kDeadmanReleased)) *deadman = false;
}

}  // namespace avt::cell
