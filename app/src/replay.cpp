#include "avt/app/replay.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

namespace avt::app {

CellFrameState FrameFromRecord(const cell::PeriodRecord& r) {
  CellFrameState s;
  s.t = r.t;
  s.joints = std::min<int>(r.joints, static_cast<int>(s.q.size()));
  for (int i = 0; i < s.joints; ++i) s.q[static_cast<size_t>(i)] = r.q[static_cast<size_t>(i)];
  s.tool = Eigen::Vector3d(r.pose[0], r.pose[1], r.pose[2]);
  s.indicator = static_cast<int>(r.indicator);
  s.has_stylus = r.has_stylus;
  s.stylus = Eigen::Vector3d(r.stylus[0], r.stylus[1], r.stylus[2]);
  s.d = r.d;
  s.phi_d = r.phi_d;
  s.force = r.has_force ? r.force_normal : 0.0;
  s.device_force = Eigen::Vector3d(r.device_force[0], r.device_force[1], r.device_force[2]);
  // the supervisor's reason is in the record's state ("holding:<why>") while it holds the robot
  // after a stop; in the other states the GUI shows none
  const bool stopped = r.indicator == safety::State::kStopped || r.indicator == safety::State::kCollision;
  s.reason = stopped && std::strncmp(r.state, "holding:", 8) == 0 ? r.state + 8 : "";
  s.holding = std::strncmp(r.state, "holding", 7) == 0;
  s.intrusion = r.intrusion;
  return s;
}

void PlayRecording(const record::Recording& recording, ReplayControl* control, const LiveOperator& live,
                   const std::function<void(const CellFrameState&)>& on_period, CloudExchange* cloud) {
  using Clock = std::chrono::steady_clock;
  double t = std::clamp(control->position.load(), recording.start(), recording.end());
  auto last = Clock::now();
  size_t shown = static_cast<size_t>(-1);
  long cloud_shown = -2;
  while (!live.stop.load()) {
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    const double seek = control->seek.exchange(-1.0);
    if (seek >= 0.0) {
      t = std::clamp(seek, recording.start(), recording.end());
    } else if (!control->paused.load()) {
      t += dt * std::clamp(control->speed.load(), 0.0, 100.0);
    }
    if (t >= recording.end()) {
      t = recording.end();
      control->paused.store(true);
    }
    control->position.store(t);
    const size_t k = recording.PeriodAt(t);
    if (k != shown) {
      on_period(FrameFromRecord(recording.periods[k]));
      shown = k;
    }
    const long c = recording.CloudAt(t);
    if (cloud && !recording.clouds.empty() && c != cloud_shown) {  // a cell without cameras: the GUI's own cloud
      if (c >= 0) {
        cloud->WriteBuffer() = recording.clouds[static_cast<size_t>(c)].points;
      } else {
        cloud->WriteBuffer().clear();
      }
      cloud->Publish();
      cloud_shown = c;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace avt::app
