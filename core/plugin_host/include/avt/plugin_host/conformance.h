// `avteleop plugins check FILE`: loads one plugin file and checks it against the ABI's contract.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avt/abi/types.h"
#include "avt/config/document.h"

namespace avt::plugin_host {

struct ConformanceOptions {
  int cycles = 3;          // create/init/activate/update/deactivate/destroy cycles per plugin
  int updates = 200;       // updates per cycle
  double period_s = 0.01;  // the period activate() is given and update() is timed against
  config::OpaqueTable params;  // the instance parameters (empty: every plugin must init on defaults)
  // on the wall clock: each update a period after the last (a device that streams on its own
  // time, e.g. a camera's replay); default: simulated time, updates back to back
  bool paced = false;
  // What the check's host offers through avt.cell-state/1 (a params file's [check] table): the
  // robot's joint state (empty: none, the extension answers not ready) and the workpiece.
  std::vector<double> robot_q;
  // and avt.robot-model/1 ([check] urdf, base_link, tip_link; its home robot_q): empty, not offered
  std::string robot_urdf, robot_base_link, robot_tip_link;
  std::string workpiece_mesh;
  avt_pose_t workpiece_pose{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0, 0.0}};
};

struct ConformanceReport {
  bool passed = false;
  std::vector<std::string> lines;  // one finding per line, "ok: ..." or "FAIL: ..."
};

// Checks: the file loads; its ABI version is compatible; entry, factory and descriptors are
// complete; each plugin creates, initialises with `params`, provides its kind's extension with no
// null function, activates, updates within its period without errors, deactivates and is
// destroyed, `cycles` times; the file unloads and loads again. In the first cycle, the whole
// surface of its kind, each item a line of the report:
//   robot       a valid finite state of joint_count() joints; its own position taken back; a NaN
//               command and one 100 rad outside the limits refused; after them, still there
//   controller  the joint count it takes; a finite command of it; no NaN command from a NaN joint
//               state or a NaN distance (refused, or a finite hold)
//   wrench      a valid finite sample; the sequence advancing
//   depth       a sane calibration; a frame of its size with data, released
//   haptic      sane limits; a finite state; a zero force taken, a NaN one refused
// The robot's, the F/T sensor's and the stylus's reads are also given an older, smaller reader
// (ABI 1.3: struct_size is the reader's capacity): writing past it fails. Every real-time call is
// timed (the report gives each entry point's mean and max) and held to the wall clock's rule:
// three calls in a row over the period fail.
ConformanceReport CheckPluginFile(const std::filesystem::path& file, const ConformanceOptions& options = {});

}  // namespace avt::plugin_host
