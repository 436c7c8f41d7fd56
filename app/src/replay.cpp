#include "avt/app/replay.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

namespace avt::app {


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
