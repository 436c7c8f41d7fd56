// One evaluation of Eqs. (1)-(3) (pose, geometric and analytic Jacobians, J_dot q_dot): the
// kinematics share of every control period.
#include <random>
#include <thread>

#include "avt/kinematics/chain.h"
#include "bench.h"

namespace avt::bench {

namespace {

void Run(const char* name, const kinematics::Chain& chain) {
  std::mt19937 rng(1);
  constexpr int kSamples = 1024;
  std::vector<kinematics::JointVector> qs, q_dots;
  for (int k = 0; k < kSamples; ++k) {
    kinematics::JointVector q(chain.num_joints()), q_dot(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) {
      const auto& j = chain.joint(i);
      const double lo = std::isfinite(j.lower) ? j.lower : -3.0, hi = std::isfinite(j.upper) ? j.upper : 3.0;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      q_dot[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    }
    qs.push_back(q);
    q_dots.push_back(q_dot);
  }
  kinematics::KinematicState state;
  volatile double sink = 0.0;  // keeps the calls from being optimised away
  auto evaluate = [&](int i) {
    const auto k = static_cast<size_t>(i % kSamples);
    chain.Evaluate(qs[k], q_dots[k], &state);
    sink = sink + state.p[0];
  };
  const Figures f = Measure(evaluate, 200);
  std::printf("%-28s joints %d  median %7.1f ns  p99 %7.1f ns  allocations/call %.3f\n", name,
              chain.num_joints(), f.median_ns, f.p99_ns, f.allocations_per_call);
}

}  // namespace

int BenchKinematics() {
  std::printf("kinematics: Chain::Evaluate = pose + geometric J + analytic J (Eq. 2) + J_dot q_dot (Eq. 3)\n");
  std::printf("machine: %u hardware threads; batches of 100 calls, 2000 batches\n",
              std::thread::hardware_concurrency());
  Run("kr6r900sixx (assets)", kinematics::Chain::FromUrdfFile(
                                  std::string(AVT_SOURCE_DIR) + "/assets/robots/kr6r900sixx/kr6r900sixx.urdf",
                                  "base_link", "polisher_tcp", 6));
  Run("seven_dof (tests)", kinematics::Chain::FromUrdfFile(
                               std::string(AVT_SOURCE_DIR) + "/tests/kinematics/data/seven_dof.urdf",
                               "world", "tool", 7));
  return 0;
}

}  // namespace avt::bench
