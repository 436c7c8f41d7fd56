// A recording played in the GUI (`avteleop replay F.mcap`, docs/RECORDING.md): the recorded
// periods drive the AV scene as the cell once did — the robot, the tool, the stylus, the state
// colours, {d, n}, the force plots and vision's cloud — on a timeline the operator pauses, seeks
// and speeds up. Nothing is commanded: no robot, no plugin, no stylus runs.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "avt/app/cell_run.h"
#include "avt/record/recording.h"

namespace avt::app {

// The timeline, shared by the GUI thread (which sets it) and the playback thread (which follows it).
struct ReplayControl {
  std::atomic<bool> paused{false};
  std::atomic<double> speed{1.0};       // 1: as recorded
  std::atomic<double> seek{-1.0};       // >= 0: jump to this time (taken by the playback, then -1)
  std::atomic<double> position{0.0};    // the time shown (s, the run's time)
  double start = 0.0, end = 0.0;        // of the recording
  std::string file, note;               // the recording and, when incomplete, why
  const record::Recording* recording = nullptr;  // the GUI's plots: the periods before the position
};

// Plays `recording` from control->position until live->stop: a frame to `on_period` whenever the
// period shown changes, the cloud of that moment to `cloud`; at the end it stays on the last
// period, paused. [the GUI's cell thread]
void PlayRecording(const record::Recording& recording, ReplayControl* control, const LiveOperator& live,
                   const std::function<void(const CellFrameState&)>& on_period, CloudExchange* cloud);

}  // namespace avt::app
