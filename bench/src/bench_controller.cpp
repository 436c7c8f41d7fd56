// One period of the high-level controller: kinematics (Eqs. 1-3), the three levels (and the robust
// mode's yaw and null-space levels), the task-priority solution, the limits and the integration.
#include <random>

#include "avt/control/task_priority_controller.h"
#include "bench.h"

namespace avt::bench {

namespace {

void Run(const char* name, const kinematics::Chain& chain, control::Mode mode) {
  control::ControllerParams params;
  params.mode = mode;
  control::TaskPriorityController controller(chain, params);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> distance(0.0005, 0.03);
  kinematics::JointVector home(6);
  home << 0.1, -1.4, 1.5, 0.2, 1.3, -0.3;
  constexpr int kSamples = 1024;
  std::vector<control::ControllerInput> inputs(kSamples);
  int active = 0;
  for (int k = 0; k < kSamples; ++k) {
    auto& in = inputs[static_cast<size_t>(k)];
    in.q = home;
    in.q_dot = kinematics::JointVector::Zero(6);
    for (int i = 0; i < 6; ++i) {
      in.q[i] += 0.05 * noise(rng);
      in.q_dot[i] = 0.1 * noise(rng);
    }
    const auto X = chain.ForwardKinematics(in.q);
    in.p_ref = X.translation() + 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    in.n = (X.linear().col(2) + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
    in.d = distance(rng);
    in.reference_valid = in.vision_valid = true;
  }
  controller.Reset(home, kinematics::JointVector::Zero(6));
  control::ControllerOutput out;
  double t = 0.0;
  auto step = [&](int i) {
    auto& in = inputs[static_cast<size_t>(i % kSamples)];
    t += params.Ts;
    in.time_s = in.robot_stamp_s = in.vision_stamp_s = in.reference_stamp_s = t;
    controller.Step(in, &out);
    if (out.terms.approach_active) ++active;
  };
  TimeBatches(step, 100, 100);  // warm-up, outside the count of active periods
  active = 0;
  const Figures f = Measure(step, 0);
  std::printf("%-34s median %7.1f ns  p99 %7.1f ns  allocations/iteration %.3f  (Level 2 active in %.0f%%)\n", name,
              f.median_ns, f.p99_ns, f.allocations_per_call, active / 2000.0);
}

}  // namespace

int BenchController() {
  std::printf("controller: TaskPriorityController::Step, KR6 R900 sixx, inputs around a working pose\n");
  std::printf("machine: %u hardware threads; batches of 100 steps, 2000 batches\n", std::thread::hardware_concurrency());
  const auto kr6 = kinematics::Chain::FromUrdfFile(
      std::string(AVT_SOURCE_DIR) + "/assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link", "polisher_tcp", 6);
  Run("robust (default)", kr6, control::Mode::kRobust);
  Run("paper_exact", kr6, control::Mode::kPaperExact);
  return 0;
}

}  // namespace avt::bench
