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
};

// Reads and validates a scenario; throws avt::ConfigError naming the file, line and key.
ScenarioConfig LoadScenarioConfig(const std::filesystem::path& file);

}  // namespace avt::config
