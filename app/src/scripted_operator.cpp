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
      case config::OperatorStep::Action::kPath: {
        Path path;
        path.points.push_back(at);
        path.length.push_back(0.0);
        for (const auto& p : step.points) {
          const Eigen::Vector3d next(p[0], p[1], p[2]);
          path.length.push_back(path.length.back() + (next - path.points.back()).norm());
          path.points.push_back(next);
        }
        const double v = step.speed > 0.0 ? step.speed : script.speed;
        const double duration = std::max(0.2, path.length.back() / v);
        t += kReactionTime;
        segments_.push_back({t, t + duration, at, path.points.back(), deadman, static_cast<int>(paths_.size())});
        paths_.push_back(std::move(path));
        t += duration;
        at = segments_.back().to;
        break;
      }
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
    if (s.path >= 0) {
      const Path& path = paths_[static_cast<size_t>(s.path)];
      *stylus = OnPath(path, shape * path.length.back());
    } else {
      *stylus = s.from + shape * (s.to - s.from);
    }
    break;
  }
}

Eigen::Vector3d ScriptedOperator::OnPath(const Path& path, double s) const {
  for (size_t i = 1; i < path.points.size(); ++i) {
    if (s <= path.length[i] || i + 1 == path.points.size()) {
      const double span = path.length[i] - path.length[i - 1];
      const double f = span > 0.0 ? std::clamp((s - path.length[i - 1]) / span, 0.0, 1.0) : 1.0;
      return path.points[i - 1] + f * (path.points[i] - path.points[i - 1]);
    }
  }
  return path.points.back();
}

}  // namespace avt::app
