#include "avt/cell/scripted_operator.h"

#include <algorithm>

namespace avt::cell {

ScriptedOperator::ScriptedOperator(const config::OperatorScript& script, const Eigen::Vector3d& start)
    : start_(start) {
  const Eigen::Vector3d up = Eigen::Vector3d(script.approach_axis[0], script.approach_axis[1],
                                             script.approach_axis[2]).normalized();
  double t = 0.0;
  Eigen::Vector3d at = start;
  bool deadman = false;
  auto motion = [&](const Eigen::Vector3d& to, double speed, bool relative) {
    const double v = speed > 0.0 ? speed : script.speed;
    const double duration = std::max(0.2, (to - at).norm() / v);
    t += kReactionTime;
    segments_.push_back({t, t + duration, at, to, deadman});
    segments_.back().relative = relative;
    t += duration;
    at = to;
  };
  for (const auto& step : script.steps) {
    if (step.at >= 0.0) t = std::max(t, step.at);
    switch (step.action) {
      case config::OperatorStep::Action::kReturn:
        // planned as staying put; the real target is the tool's position when it starts
        segments_.push_back({t, t + step.time, at, at, deadman});
        segments_.back().to_tool = true;
        t += step.time;
        break;
      case config::OperatorStep::Action::kEngage:
      case config::OperatorStep::Action::kRelease:
        deadman = step.action == config::OperatorStep::Action::kEngage;
        segments_.push_back({t, t, at, at, deadman});
        break;
      case config::OperatorStep::Action::kMove:
        motion(Eigen::Vector3d(step.to[0], step.to[1], step.to[2]), step.speed, false);
        break;
      case config::OperatorStep::Action::kPress:
        motion(at - step.depth * up, step.speed, true);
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
      case config::OperatorStep::Action::kSlow:
        speed_factors_.emplace_back(t, step.factor);
        break;
      case config::OperatorStep::Action::kWait:
        segments_.push_back({t, t + step.time, at, at, deadman});
        t += step.time;
        break;
    }
  }
}

double ScriptedOperator::SpeedFactor(double t) const {
  double factor = 1.0;
  for (const auto& [from, f] : speed_factors_) {
    if (t < from) break;
    factor = f;
  }
  return factor;
}

void ScriptedOperator::Capture(size_t i, const Eigen::Vector3d& tool) {
  Segment& r = segments_[i];
  r.captured = true;
  const Eigen::Vector3d shift = tool - r.to;
  r.to = tool;
  // what follows starts from there: relative steps move along, the first absolute one starts there
  for (size_t j = i + 1; j < segments_.size(); ++j) {
    Segment& s = segments_[j];
    if (s.to_tool) break;
    if (s.path >= 0) {
      Path& path = paths_[static_cast<size_t>(s.path)];
      path.points.front() = segments_[j - 1].to;
      for (size_t k = 1; k < path.points.size(); ++k) {
        path.length[k] = path.length[k - 1] + (path.points[k] - path.points[k - 1]).norm();
      }
      s.from = segments_[j - 1].to;
      break;
    }
    const bool absolute = !s.relative && (s.to - s.from).norm() > 0.0;
    s.from = segments_[j - 1].to;
    if (absolute) break;
    s.to += shift;
  }
}

void ScriptedOperator::Sample(double t, const Eigen::Vector3d& tool, Eigen::Vector3d* stylus, bool* deadman) {
  *stylus = start_;
  *deadman = false;
  for (size_t i = 0; i < segments_.size(); ++i) {  // a script has tens of steps: a scan is cheap enough
    const Segment& s = segments_[i];
    if (t < s.t0) break;
    if (s.to_tool && !s.captured) Capture(i, tool);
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

}  // namespace avt::cell
