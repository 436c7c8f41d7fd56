// A scenario: which cell, for how long, and what the (scripted) operator does in it.
// Every key is documented in docs/SCENARIOS.md; unknown keys are errors with file and line.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace avt::config {

// One step of the scripted operator standing in for the haptic stylus.
struct OperatorStep {
  enum class Action { kEngage, kRelease, kMove, kPress, kWait, kPath, kReturn, kSlow };
  Action action = Action::kWait;
  std::array<double, 3> to{};  // m, B: kMove's target of the stylus (the tool-position reference)
  double speed = 0.0;          // m/s: kMove, kPress; 0 = the operator's default speed
  double depth = 0.0;          // m: kPress, how far to push along -approach_axis (negative pulls back)
  double time = 0.0;           // s: kWait; kReturn's duration
  std::vector<std::array<double, 3>> points;  // m, B: kPath, followed in order from where the stylus is
  int line = 0;
  double at = -1.0;            // s: the step starts no earlier than this (< 0: right after the previous)
  double factor = 1.0;         // kSlow: the velocity reduction from now on, (0, 1]
};

struct OperatorScript {
  double speed = 0.03;                       // m/s, the hand's average speed
  std::array<double, 3> approach_axis{0, 0, 1};  // "up": press pushes against it
  std::vector<OperatorStep> steps;
};

// The workpiece where it really is, when that differs from the cell's nominal pose: the door
// misplaced on its fixture. `registered`: whether the vision system has measured the real pose
// (the registration of the vision issue); if not, {d, n} comes from the nominal model.
struct WorkpieceMisplacement {
  std::array<double, 3> offset_xyz{};  // m, added to the nominal position (in B)
  std::array<double, 3> offset_rpy{};  // rad, turned about the workpiece's own origin and axes
  bool registered = false;
};

// The workpiece bumped during the run: from `at` on it really is at the nominal pose plus this
// offset (vision has to notice and re-register it). `[[workpiece.move]]`.
struct WorkpieceMove {
  double at = 0.0;                     // s
  std::array<double, 3> offset_xyz{};  // m, from the nominal pose (like WorkpieceMisplacement)
  std::array<double, 3> offset_rpy{};  // rad
  int line = 0;
};

// Something the cell's model does not have, seen by the simulated depth cameras only (the
// simulated robot and F/T sensor do not touch it): a person's forearm, a cable, a box.
// `[[object]]`: it moves in a straight line from `xyz` to `to` between `start` and `end`, is in
// the scene from `appear` to `vanish`.
struct SceneObject {
  enum class Shape { kBox, kCylinder };
  Shape shape = Shape::kBox;
  std::string name;
  std::array<double, 3> size{};  // box: extents (m); cylinder: radius, length (along its z)
  std::array<double, 3> xyz{}, rpy{};  // m, rad, B: the pose at `start`
  std::array<double, 3> to{};          // m, B: the position at `end` (default: xyz)
  double start = 0.0, end = 0.0;       // s
  double appear = 0.0, vanish = 1e9;   // s
  int line = 0;
};

// A fault injected into a run: a stream that stops, or starts sending NaN, for a while.
struct Fault {
  enum class Kind {
    kVisionDropout, kVisionNaN, kOperatorLinkLost,
    kWrenchNaN,        // the F/T sensor reads NaN
    kForceSpike,       // `force` (N, B) added to the compensated F/T reading: a collision
    kDeadmanReleased,  // the operator's hand lets go of the deadman
    kHapticDropout,    // the stylus stops answering
  };
  Kind kind = Kind::kVisionDropout;
  double start = 0.0;     // s
  double duration = 0.0;  // s
  std::array<double, 3> force{};  // N, B: kForceSpike
  int line = 0;
};

struct ScenarioConfig {
  std::filesystem::path source;
  std::string name;
  std::filesystem::path cell;  // the cell config it runs on
  double duration = 60.0;      // s of simulated time
  bool has_operator = false;
  OperatorScript operator_script;
  bool misplaced = false;
  WorkpieceMisplacement misplacement;
  std::vector<Fault> faults;
  std::vector<WorkpieceMove> workpiece_moves;  // in time order
  std::vector<SceneObject> objects;
};

// Reads and validates a scenario; throws avt::ConfigError naming the file, line and key.
ScenarioConfig LoadScenarioConfig(const std::filesystem::path& file);

}  // namespace avt::config
