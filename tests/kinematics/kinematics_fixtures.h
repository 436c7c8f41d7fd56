// The robots every kinematics test runs on: the KR6 of the assets and two differently built URDFs.
#pragma once

#include <random>
#include <string>

#include "avt/kinematics/chain.h"
#include "test_support.h"

namespace avt::test {

inline kinematics::Chain Kr6() {
  return kinematics::Chain::FromUrdfFile(
      SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link", "polisher_tcp", 6);
}

inline kinematics::Chain SevenDof() {
  return kinematics::Chain::FromUrdfFile(TestDataDir() / "kinematics/data/seven_dof.urdf", "world",
                                         "tool", 7);
}

inline kinematics::Chain Gantry() {
  return kinematics::Chain::FromUrdfFile(TestDataDir() / "kinematics/data/gantry.urdf", "base",
                                         "tip", 3);
}

// A configuration drawn uniformly within the limits (continuous joints in [-pi, pi]), shrunk by
// `margin` so that finite differences stay inside.
inline kinematics::JointVector RandomConfiguration(const kinematics::Chain& chain, std::mt19937& rng,
                                                   double margin = 0.05) {
  kinematics::JointVector q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    const auto& j = chain.joint(i);
    const double lo = std::isfinite(j.lower) ? j.lower + margin : -3.14159;
    const double hi = std::isfinite(j.upper) ? j.upper - margin : 3.14159;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace avt::test
