#include "avt/app/scripted_operator.h"

#include <algorithm>

namespace avt::app {

ScriptedOperator::ScriptedOperator(const config::OperatorScript& script, const Eigen::Vector3d& start)
    : start_(start) {
  const Eigen::Vector3d up = Eigen::Vector3d(script.approach_axis[0], script.approach_axis[1],
                                             script.approach_axis[2]).normalized();
  double t = 0.0;
  Eigen::Vector3d at = start;
  bool deadman = false;
  auto motion = [&](const Eigen::Vector3d& to, double speed) {
    const double v = speed > 0.0 ? speed : script.speed;
    const double duration = std::max(0.2, (to - at).norm() / v);
    t += kReactionTime;
    segments_.push_back({t, t + duration, at, to, deadman});
    t += duration;
    at = to;
  };
  for (const auto& step : script.steps) {
    switch (step.action) {
      case config::OperatorStep::Action::kEngage:
      case config::OperatorStep::Action::kRelease:
        deadman = step.action == config::OperatorStep::Action::kEngage;
        segments_.push_back({t, t, at, at, deadman});
        break;
      case config::OperatorStep::Action::kMove:
        motion(Eigen::Vector3d(step.to[0], step.to[1], step.to[2]), step.speed);
        break;
      case config::OperatorStep::Action::kPress:
        motion(at - step.depth * up, step.speed);
        break;
      case config::OperatorStep::Action::kWait:
        segments_.push_back({t, t + step.time, at, at, deadman});
        t += step.time;
        break;
    }
  }
}

void ScriptedOperator::Sample(double t, Eigen::Vector3d* stylus, bool* deadman) const {
  *stylus = start_;
  *deadman = false;
  for (const Segment& s : segments_) {  // a script has tens of steps: a scan is cheap enough
    if (t < s.t0) break;
    *deadman = s.deadman;
    if (t >= s.t1) {
      *stylus = s.to;
      continue;
    }
    const double tau = (t - s.t0) / (s.t1 - s.t0);
    const double shape = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    *stylus = s.from + shape * (s.to - s.from);
    break;
  }
}

}  // namespace avt::app
