// Scenarios: the scripted operator, and experiment 1 run headless as a user runs it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <vector>

#include "avt/cell/scripted_operator.h"
#include "test_support.h"

TEST_CASE("the scripted operator moves like a hand: minimum jerk, no jumps, the deadman on cue") {
  avt::config::OperatorScript script;
  script.speed = 0.05;
  using Action = avt::config::OperatorStep::Action;
  script.steps = {{Action::kEngage, {}, 0, 0, 0, {}, 0},
                  {Action::kMove, {0.1, 0.0, 0.0}, 0.0, 0, 0, {}, 0},
                  {Action::kPress, {}, /*speed=*/0.02, /*depth=*/0.03, 0, {}, 0},
                  {Action::kWait, {}, 0, 0, 1.0, {}, 0},
                  {Action::kRelease, {}, 0, 0, 0, {}, 0}};
  avt::cell::ScriptedOperator op(script, Eigen::Vector3d::Zero());
  // engage at 0, 0.2 s reaction, 2 s for 0.1 m at 0.05 m/s, 0.2 s, 1.5 s for 3 cm at 0.02 m/s, 1 s wait
  CHECK(op.duration() == doctest::Approx(0.2 + 2.0 + 0.2 + 1.5 + 1.0));
  Eigen::Vector3d p, previous = Eigen::Vector3d::Zero();
  bool deadman;
  double max_step = 0.0;
  for (double t = 0.0; t < 6.0; t += 0.001) {
    op.Sample(t, Eigen::Vector3d::Zero(), &p, &deadman);
    max_step = std::max(max_step, (p - previous).norm());
    previous = p;
    if (t > 0.0 && t < 4.9) CHECK(deadman);
  }
  // minimum jerk peaks at 1.875 x the average speed: 0.094 m/s, 94 um per ms
  CHECK(max_step < 0.05 * 1.875 * 0.001 + 1e-9);
  op.Sample(1.2, Eigen::Vector3d::Zero(), &p, &deadman);  // half way through the move
  CHECK(p.x() == doctest::Approx(0.05).epsilon(1e-9));
  op.Sample(10.0, Eigen::Vector3d::Zero(), &p, &deadman);
  CHECK((p - Eigen::Vector3d(0.1, 0.0, -0.03)).norm() < 1e-12);
  CHECK_FALSE(deadman);
}

namespace {

// Runs a shipped scenario with the real executable and returns the log's rows, split in cells
// (and, in `output`, what it printed).
std::vector<avt::test::CsvRow> RunScenarioFile(const std::filesystem::path& file, const std::string& name,
                                                     std::string* output = nullptr) {
  const auto dir = avt::test::ScratchDir("scenario_" + name);
  const std::string command = std::string(AVT_EXECUTABLE) + " run --headless --scenario " + file.string() +
                              " --log " + (dir / "log.csv").string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::string text;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) text += buffer;
  const int status = pclose(pipe);
  INFO(text);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  if (output) *output = text;
  const auto rows = avt::test::ReadCsvLog(dir / "log.csv");
  return rows;
}

std::vector<avt::test::CsvRow> RunScenario(const std::string& name, std::string* output = nullptr) {
  return RunScenarioFile(avt::test::SourceDir() / "assets/scenarios" / (name + ".toml"), name, output);
}

// Log columns by name (docs/CONFIG.md, "The run's log").
constexpr const char* kIndicator = "indicator";
constexpr const char* kToolSpeed = "tool_speed";
constexpr const char* kDeviceForce = "device_fx";
constexpr const char* kIntrusion = "intrusion";

// The supervisor's transitions the run printed: (time, from, to, reason).
struct Transition {
  double t;
  std::string from, to, reason;
};
std::vector<Transition> Transitions(const std::string& output) {
  std::vector<Transition> out;
  std::stringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find(" s] supervisor: ");
    if (line.empty() || line[0] != '[' || at == std::string::npos) continue;
    Transition tr;
    tr.t = std::stod(line.substr(1, at - 1));
    std::string rest = line.substr(at + 16);
    const auto arrow = rest.find(" -> ");
    tr.from = rest.substr(0, arrow);
    rest = rest.substr(arrow + 4);
    const auto paren = rest.find(" (");
    tr.to = rest.substr(0, paren);
    if (paren != std::string::npos) tr.reason = rest.substr(paren + 2, rest.size() - paren - 3);
    out.push_back(tr);
  }
  return out;
}

// "at the end X mm / Y deg from where it really is" in the run's summary; -1 when absent.
double RegistrationErrorMm(const std::string& output) {
  const auto end = output.find(" mm / ", output.find("vision registered the workpiece"));
  if (output.find("vision registered the workpiece") == std::string::npos || end == std::string::npos) return -1.0;
  const auto start = output.rfind("at the end ", end);
  return std::stod(output.substr(start + 11, end - start - 11));
}

// The number after `key` in `output` (the first occurrence after `after`).
double NumberAfter(const std::string& output, const std::string& key, const std::string& after = "") {
  const auto from = after.empty() ? 0 : output.find(after);
  const auto at = output.find(key, from == std::string::npos ? 0 : from);
  REQUIRE(at != std::string::npos);
  return std::stod(output.substr(at + key.size()));
}

// Three columns from `first` on (x, y, z of one vector).
Eigen::Vector3d Column3(const avt::test::CsvRow& cells, const char* first) {
  return {std::stod(cells[first]), std::stod(cells.After(first, 1)), std::stod(cells.After(first, 2))};
}

}  // namespace

TEST_CASE("experiment 1 headless: the tool reaches the three goals, never closer than eps_d") {
  const auto rows = RunScenario("experiment1_three_points");
  const Eigen::Vector3d goals[] = {{0.600, -0.150, 0.2639}, {0.500, 0.050, 0.2697}, {0.340, 0.180, 0.2816}};
  double closest[3] = {1e9, 1e9, 1e9}, min_d = 1e9;
  double force_sum = 0.0, force_max = 0.0, free_max = 0.0, orientation_max = 0.0;
  int contact_samples = 0;
  std::string last_state;
  for (const auto& cells : rows) {
    const Eigen::Vector3d tool = Column3(cells, "x");
    if (!cells["force_normal"].empty()) {  // after the tare: compensated forces
      const Eigen::Vector3d f = Column3(cells, "fx");
      const double normal = std::stod(cells["force_normal"]);
      if (std::stod(cells["d"]) > 0.01) free_max = std::max(free_max, f.norm());  // 1 cm away: no contact
      if (normal > 0.5) {
        force_sum += normal;
        force_max = std::max(force_max, normal);
        ++contact_samples;
      }
    }
    for (int g = 0; g < 3; ++g) closest[g] = std::min(closest[g], (tool - goals[g]).norm());
    min_d = std::min(min_d, std::stod(cells["d"]));
    last_state = cells["state"];
    // roll/pitch tracking: near the door, the tool axis along n
    if (std::stod(cells["d"]) < 0.02 && cells["state"] == "engaged") {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(std::stod(cells["yaw"]), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(std::stod(cells["pitch"]), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(std::stod(cells["roll"]), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const double error = std::acos(std::clamp(R.col(2).dot(Column3(cells, "nx")), -1.0, 1.0)) * 180.0 / M_PI;
      orientation_max = std::max(orientation_max, error);
    }
  }
  MESSAGE("closest to the goals: " << closest[0] * 1e3 << ", " << closest[1] * 1e3 << ", " << closest[2] * 1e3
                                   << " mm; min d " << min_d * 1e3 << " mm");
  for (double c : closest) CHECK(c < 0.003);  // eps_d = 2 mm above each goal, within 1 mm
  MESSAGE("tool axis vs n within 20 mm of the door: max " << orientation_max << " deg");
  CHECK(orientation_max < 1.0);
  // the contact force, from the pad model calibrated on the paper (plugins/wrench/sim/README.md)
  REQUIRE(contact_samples > 1000);
  const double mean = force_sum / contact_samples;
  MESSAGE("contact: " << contact_samples * 0.01 << " s, mean " << mean << " N, max " << force_max
                      << " N; out of contact the compensated force stays below " << free_max << " N");
  CHECK(mean > 5.0 - 1.5);
  CHECK(mean < 5.0 + 1.5);
  CHECK(force_max < 17.0);  // the expert's maximum
  // tool compensation: out of contact the weight and the bias are gone, only the noise is left
  CHECK(free_max < 0.5);
  CHECK(min_d > 0.002 - 0.0005);
  CHECK(last_state.find("deadman released") != std::string::npos);  // the operator let go: held
}

TEST_CASE("experiment 2 headless: the profiling path is followed within 1.5 mm, in contact") {
  const auto rows = RunScenario("experiment2_profiling_path");
  // the path on the surface; the tool rides eps_d above it, so deviation is measured across it,
  // in the surface's tangent plane (the component along n removed)
  const Eigen::Vector3d P[] = {{0.550, -0.150, 0.26635}, {0.550, 0.050, 0.26885}, {0.470, 0.150, 0.26689}};
  std::vector<double> deviations;
  double min_d = 1e9;
  for (const auto& cells : rows) {
    const Eigen::Vector3d tool = Column3(cells, "x"), ref = Column3(cells, "x_ref"), n = Column3(cells, "nx");
    const double d = std::stod(cells["d"]);
    min_d = std::min(min_d, d);
    // on the path: the stylus has left its start, not reached its end, and the tool is down
    const bool on_path = (ref - P[0]).head<2>().norm() > 0.002 && (ref - P[2]).head<2>().norm() > 0.002 && d < 0.004;
    if (!on_path) continue;
    double lateral = 1e9;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d ab = P[i + 1] - P[i];
      const double s = std::clamp((tool - P[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const Eigen::Vector3d e = tool - (P[i] + s * ab);
      lateral = std::min(lateral, (e - e.dot(n) * n).norm());
    }
    deviations.push_back(lateral);
  }
  REQUIRE(deviations.size() > 2000);  // 27 s along the 0.33 m path at 0.01 m/s
  double mean = 0, max = 0;
  for (double v : deviations) {
    mean += v / deviations.size();
    max = std::max(max, v);
  }
  double variance = 0;
  for (double v : deviations) variance += (v - mean) * (v - mean) / deviations.size();
  MESSAGE("path deviation: max " << max * 1e3 << " mm, std " << std::sqrt(variance) * 1e3 << " mm over "
                                 << deviations.size() << " periods; min d " << min_d * 1e3 << " mm");
  // the paper's 6 mm / 2.2 mm include a human hand; here the simulated hand on the stylus gives way
  // to Eq. (10)'s pull (300 N/m grip) and the controller adds its share (0.66 mm max, 0.10 mm std
  // with an ideal stylus)
  CHECK(max < 0.003);
  CHECK(std::sqrt(variance) < 0.001);
  CHECK(min_d > 0.002 - 0.0005);
}

TEST_CASE("a door misplaced by 2 cm and 3 deg: why registration matters") {
  auto max_force = [](const std::vector<avt::test::CsvRow>& rows) {
    double max = 0.0;
    for (const auto& cells : rows) {
      if (!cells["force_normal"].empty()) max = std::max(max, std::stod(cells["force_normal"]));
    }
    return max;
  };
  std::string output;
  const auto rows = RunScenario("misplaced_door_unregistered", &output);
  const double unregistered = max_force(rows);
  MESSAGE("unregistered: max pressing force " << unregistered << " N");
  // the controller keeps eps_d from the nominal door and drives the pad into the real one (74 N
  // before the supervisor existed); the F/T threshold (20 N) stops it: red, held, then the
  // operator lifts the stylus: orange, the force falls under 10 N: green/blue
  CHECK(unregistered > 20.0);
  CHECK(unregistered < 30.0);
  CHECK(output.find("the workpiece is not where the model says (register it)") != std::string::npos);
  const auto tr = Transitions(output);
  std::vector<std::string> states;
  for (const auto& x : tr) states.push_back(x.to);
  REQUIRE(states.size() >= 4);
  CHECK(states[0] == "near");
  CHECK(states[1] == "engaged");
  CHECK(states[2] == "collision");
  CHECK(states[3] == "retreat");
  CHECK((states[4] == "near" || states[4] == "far"));
  // after the collision the tool is at rest within 0.1 s and stays until the operator retreats
  double collision_t = tr[2].t, retreat_t = tr[3].t, stopped_after = -1.0;
  for (const auto& cells : rows) {
    const double t = std::stod(cells["t"]);
    if (t >= collision_t && t < retreat_t && stopped_after < 0 && std::stod(cells[kToolSpeed]) < 0.001) {
      stopped_after = t - collision_t;
    }
    if (t > collision_t + 0.2 && t < retreat_t) CHECK(std::stod(cells[kToolSpeed]) < 0.001);
    if (t > collision_t && t < retreat_t - 0.01) CHECK(cells[kIndicator] == "collision");
  }
  MESSAGE("collision at " << collision_t << " s: stopped after " << stopped_after << " s; retreat at " << retreat_t);
  CHECK(stopped_after >= 0.0);
  CHECK(stopped_after <= 0.1);
  const double registered = max_force(RunScenario("misplaced_door_registered", &output));
  MESSAGE("registered: max pressing force " << registered << " N");
  CHECK(registered < 17.0);
  CHECK(output.find("register it") == std::string::npos);
  // registered for real: the cell's three simulated Kinect v1 (plugins) and core/vision's registration
  CHECK(output.find("vision: registration accepted") != std::string::npos);
  const double error_mm = RegistrationErrorMm(output);
  MESSAGE("registration error " << error_mm << " mm (against the truth)");
  CHECK(error_mm >= 0.0);
  CHECK(error_mm < 0.3);  // measured 0.10 mm (docs/VISION.md); the goal is 0.3 mm
}

TEST_CASE("every fault stops the robot within its stated stop time (docs/SAFETY.md), and the operator re-engages") {
  std::string output;
  const auto rows = RunScenario("faults", &output);
  const auto transitions = Transitions(output);
  struct Expected {
    double start;
    const char* to;      // the supervisor's state
    const char* reason;  // what it says
    double detect;       // s: the watchdog's bound, two periods of its stream
    double stop;         // s: the stop time docs/SAFETY.md states
  };
  const Expected expected[] = {
      {6.0, "stopped", "watchdog: vision late", 0.020, 0.20},
      {16.0, "stopped", "watchdog: vision not finite", 0.020, 0.20},
      {26.0, "stopped", "watchdog: operator_link late", 0.002, 0.20},
      {36.0, "stopped", "watchdog: wrench not finite", 0.020, 0.20},
      {46.0, "near", "", 0.002, 0.20},  // the deadman released: a smooth stop, no fault
      {56.0, "stopped", "watchdog: haptic late", 0.002, 0.20},
      {66.0, "collision", "collision: F/T force above the threshold", 0.010, 0.20},
  };
  for (const Expected& e : expected) {
    INFO("fault at " << e.start << " s");
    // detection: the first transition out of engaged after the fault
    const Transition* hit = nullptr;
    for (const auto& tr : transitions) {
      if (tr.t >= e.start && tr.from == "engaged") {
        hit = &tr;
        break;
      }
    }
    REQUIRE(hit);
    CHECK(hit->to == e.to);
    CHECK(hit->reason == e.reason);
    CHECK(hit->t - e.start <= e.detect + 1e-6);
    // the stop: the tool was moving, and is at rest (under 1 mm/s) within the stated time
    double speed_before = 0.0, stopped_after = -1.0;
    bool engaged_again = false;
    for (const auto& cells : rows) {
      const double t = std::stod(cells["t"]);
      if (t > e.start - 0.3 && t < e.start) speed_before = std::max(speed_before, std::stod(cells[kToolSpeed]));
      if (t >= e.start && stopped_after < 0 && std::stod(cells[kToolSpeed]) < 0.001) stopped_after = t - e.start;
      if (t > e.start && t < e.start + 1.0 && stopped_after >= 0 && t > e.start + stopped_after + 0.05) {
        CHECK(std::stod(cells[kToolSpeed]) < 0.002);  // and stays at rest while the fault lasts
      }
      if (t > e.start + 3.0 && t < e.start + 6.0 && cells[kIndicator] == "engaged") engaged_again = true;
    }
    MESSAGE(std::string(e.to) << " after " << (hit->t - e.start) * 1e3 << " ms (" << hit->reason << "); moving at " << speed_before
                 << " m/s, at rest after " << stopped_after << " s");
    CHECK(speed_before > 0.01);
    CHECK(stopped_after > 0.0);
    CHECK(stopped_after <= e.stop);
    CHECK(engaged_again);  // released, returned to the tool, engaged again
  }
}

TEST_CASE("measured: Eq. (10)'s A_h read per cm (2 N s^2/m) is not stable in the closed loop; 0.02 is") {
  // the same experiment 1 on a copy of the teleoperation cell with gains [450, 10, 2]
  const auto dir = avt::test::ScratchDir("inertia_per_cm");
  const auto assets = avt::test::SourceDir() / "assets";
  std::ifstream in(assets / "cells/teleoperation.toml");
  std::stringstream cell;
  for (std::string line; std::getline(in, line);) {
    for (size_t at; (at = line.find("\"../")) != std::string::npos;) line.replace(at, 4, "\"" + assets.string() + "/");
    cell << line << "\n";
    if (line.rfind("anchor = ", 0) == 0) cell << "gains = [450.0, 10.0, 2.0]\n";
  }
  std::ofstream(dir / "cell.toml") << cell.str();
  std::ifstream scenario_in(assets / "scenarios/experiment1_three_points.toml");
  std::stringstream scenario;
  for (std::string line; std::getline(scenario_in, line);) {
    scenario << (line.rfind("cell = ", 0) == 0 ? "cell = \"" + (dir / "cell.toml").string() + "\"" : line) << "\n";
  }
  std::ofstream(dir / "scenario.toml") << scenario.str();
  auto saturated = [](const std::vector<avt::test::CsvRow>& rows) {
    int n = 0, at_limit = 0;
    for (const auto& cells : rows) {
      if (cells[kDeviceForce].empty()) continue;
      ++n;
      if (std::abs(std::stod(cells[kDeviceForce])) > 0.99) ++at_limit;
    }
    return n ? static_cast<double>(at_limit) / n : 0.0;
  };
  auto closest = [](const std::vector<avt::test::CsvRow>& rows) {
    double d = 1e9;
    for (const auto& cells : rows) d = std::min(d, cells.Number("d"));
    return d;
  };
  const auto per_cm_rows = RunScenarioFile(dir / "scenario.toml", "inertia_per_cm_run");
  const auto shipped_rows = RunScenario("experiment1_three_points");
  const double per_cm = saturated(per_cm_rows), shipped = saturated(shipped_rows);
  MESSAGE("device x force at its 1 N limit: " << per_cm * 100 << " % of the run with A_h = 2, " << shipped * 100
                                              << " % with the shipped 0.02; closest approach " << closest(per_cm_rows) * 1e3
                                              << " mm / " << closest(shipped_rows) * 1e3 << " mm");
  // with 2 N s^2/m the operator cannot do the task: the rendered inertia pushes the hand back and
  // the tool never reaches the door (measured: 11.9 mm at the closest; the goals are 2 mm off it)
  CHECK(closest(per_cm_rows) > 0.005);
  CHECK(closest(shipped_rows) < 0.0025);
  CHECK(shipped < 0.05);
}

TEST_CASE("the velocity reduction (a `slow` step) bounds the tool's speed; without it the tool is faster") {
  const auto dir = avt::test::ScratchDir("slow_scenarios");
  const auto cell = (avt::test::SourceDir() / "assets/cells/teleoperation.toml").string();
  auto write = [&](const std::string& name, bool slow) {
    std::ofstream f(dir / (name + ".toml"));
    f << "cell = \"" << cell << "\"\nduration = 12.0\n[operator]\nspeed = 0.1\n"
      << "[[operator.step]]\naction = \"wait\"\ntime = 1.0\n[[operator.step]]\naction = \"engage\"\n";
    if (slow) f << "[[operator.step]]\naction = \"slow\"\nfactor = 0.2\n";  // 20 % of 0.25 m/s
    f << "[[operator.step]]\naction = \"move\"\nto = [0.45, 0.25, 0.55]\n";
    return dir / (name + ".toml");
  };
  auto max_speed_and_end = [](const std::vector<avt::test::CsvRow>& rows, Eigen::Vector3d* end) {
    double v = 0.0;
    for (const auto& cells : rows) v = std::max(v, std::stod(cells[kToolSpeed]));
    *end = Column3(rows.back(), "x");
    return v;
  };
  Eigen::Vector3d end_slow, end_fast;
  const double slow = max_speed_and_end(RunScenarioFile(write("slow", true), "slow_run"), &end_slow);
  const double fast = max_speed_and_end(RunScenarioFile(write("fast", false), "fast_run"), &end_fast);
  MESSAGE("tool speed at most " << slow << " m/s with the reduction to 0.05 m/s, " << fast << " m/s without");
  CHECK(slow < 0.05 * 1.1);
  CHECK(fast > 0.1);
  const Eigen::Vector3d target(0.45, 0.25, 0.55);
  CHECK((end_slow - target).norm() < 0.015);  // slower, but it gets there
  CHECK((end_fast - target).norm() < 0.015);
}

namespace {

// An intrusion scenario: something enters the workspace at `enter_t` and is gone at `leave_t`; the
// robot must stop within three Kinect v2 frames of it entering, come to rest within a controlled
// stop's time, not move or engage while it is there, and engage again once it left and the stop
// cleared (1 s). `flagged_throughout`: every row in between has the log's intrusion flag (a thin
// object may drop out of single frames: the stop holds regardless).
void CheckIntrusionStop(const std::vector<avt::test::CsvRow>& rows, const std::string& output, double enter_t,
                        double leave_t, bool flagged_throughout) {
  const auto transitions = Transitions(output);
  double stop_t = -1.0, resumed_t = -1.0;
  for (const auto& tr : transitions) {
    if (tr.to == "stopped" && tr.reason.find("intrusion stop") != std::string::npos && stop_t < 0) stop_t = tr.t;
    if (stop_t > 0 && tr.from == "near" && tr.to == "engaged") resumed_t = tr.t;
  }
  MESSAGE("intrusion stop at " << stop_t << " s (it entered at " << enter_t << " s); engaged again at " << resumed_t << " s");
  CHECK(stop_t > enter_t);
  CHECK(stop_t < enter_t + 0.3);  // within three frames of entering
  CHECK(resumed_t > leave_t + 1.0);  // not before it left and the stop cleared (1 s)
  // the robot at rest within the stop time of a controlled stop (docs/SAFETY.md: 0.2 s), and no
  // motion while it is in the workspace
  double at_rest = -1.0, max_speed_in = 0.0;
  bool engaged_during = false;
  size_t flagged = 0, rows_in = 0;
  for (const auto& cells : rows) {
    const double t = std::stod(cells["t"]);
    const double speed = std::stod(cells[kToolSpeed]);
    if (t > stop_t && t < leave_t) {
      if (cells[kIndicator] == "engaged") engaged_during = true;
      ++rows_in;
      flagged += cells[kIntrusion] == "1";
      if (flagged_throughout && cells[kIntrusion] != "1" && t < leave_t - 0.1) FAIL_CHECK("no intrusion flagged at " << t << " s");
      if (at_rest < 0 && speed < 1e-3) at_rest = t;
      if (t > stop_t + 0.2) max_speed_in = std::max(max_speed_in, speed);
    }
    if (t < enter_t - 0.05) CHECK(cells[kIntrusion] == "0");
  }
  MESSAGE("at rest " << at_rest - stop_t << " s after the stop; fastest later " << max_speed_in << " m/s; intrusion flagged in "
                     << 100.0 * static_cast<double>(flagged) / static_cast<double>(std::max<size_t>(rows_in, 1))
                     << " % of the periods in between");
  CHECK_FALSE(engaged_during);
  CHECK(at_rest - stop_t < 0.2);
  CHECK(max_speed_in < 1e-3);
}

}  // namespace

TEST_CASE("vision: an arm reaching into the workspace stops the robot; it resumes once the arm is gone") {
  std::string output;
  const auto rows = RunScenario("arm_intrusion", &output);
  // the forearm's tip crosses into the workspace (y < 0.9 m) at 5.97 s; the Kinect v2 runs at 10 Hz
  CheckIntrusionStop(rows, output, 5.97, 10.0, true);
}

TEST_CASE("vision: a cable hanging into the workspace stops the robot too (a thin object)") {
  std::string output;
  const auto rows = RunScenario("cable_hanging", &output);
  // the cable (12 mm) is lowered into the workspace from 5.0 s (its lower end at z < 1.3 m at once)
  CheckIntrusionStop(rows, output, 5.0, 10.0, false);
}

TEST_CASE("vision: 60 s of the modelled cell alone raise no intrusion and no refit") {
  std::string output;
  const auto rows = RunScenario("vision_no_intrusion", &output);
  const double checked = NumberAfter(output, "vision checked ");
  const double with_one = NumberAfter(output, "frame sets for intrusions: ");
  const double largest = NumberAfter(output, "largest unexplained cluster ");
  MESSAGE(checked << " frame sets checked over 60 s, " << with_one << " with an intrusion, largest unexplained cluster "
                  << largest << " points (40 make an intrusion)");
  CHECK(checked >= 600);
  CHECK(with_one == 0);
  CHECK(largest < 40);
  CHECK(output.find("fit degraded") == std::string::npos);
  for (const auto& cells : rows) CHECK(cells[kIntrusion] == "0");
  // the robot did its work: pressed at both goals
  double max_force = 0.0;
  for (const auto& cells : rows) {
    if (!cells["force_normal"].empty()) max_force = std::max(max_force, std::stod(cells["force_normal"]));
  }
  CHECK(max_force > 3.0);
  CHECK(max_force < 17.0);
}

namespace {

// The door moves at `moved_t` (a [[workpiece.move]]): two degraded fit checks at 2 Hz stop the
// robot, vision re-registers it within a check, the registered pose is within the goal of the
// truth, and the F/T never sees a collision. Returns the supervisor's transitions.
std::vector<Transition> CheckReRegistration(const std::string& output, double moved_t) {
  const auto transitions = Transitions(output);
  double stop_t = -1.0, resume_t = -1.0;
  for (const auto& tr : transitions) {
    if (tr.to == "stopped" && tr.reason.find("re-registering") != std::string::npos && stop_t < 0) stop_t = tr.t;
    if (stop_t > 0 && tr.from == "stopped" && resume_t < 0) resume_t = tr.t;
  }
  MESSAGE("moved at " << moved_t << " s: stopped at " << stop_t << " s, re-registered (stop cleared) at " << resume_t << " s");
  CHECK(stop_t >= moved_t);
  CHECK(stop_t <= moved_t + 2 * 0.5 + 1e-6);  // two degraded checks at 2 Hz
  CHECK(resume_t > stop_t);
  CHECK(resume_t <= stop_t + 1.0 + 1e-6);
  CHECK(NumberAfter(output, "fit degraded in ") == 2);  // not before the move, and not after the new registration
  const double error_mm = RegistrationErrorMm(output);
  MESSAGE("the re-registered door: " << error_mm << " mm from where it really is");
  CHECK(error_mm >= 0.0);
  CHECK(error_mm < 0.3);  // the goal
  for (const auto& tr : transitions) CHECK(tr.to != "collision");
  return transitions;
}

// The largest pressing force (N) before and after t.
std::pair<double, double> PressingBeforeAfter(const std::vector<avt::test::CsvRow>& rows, double t_split) {
  double before = 0.0, after = 0.0;
  for (const auto& cells : rows) {
    if (cells["force_normal"].empty()) continue;
    const double t = std::stod(cells["t"]), f = std::stod(cells["force_normal"]);
    (t < t_split ? before : after) = std::max(t < t_split ? before : after, f);
  }
  return {before, after};
}

}  // namespace

TEST_CASE("vision: a door bumped during the task is noticed, re-registered, and treated as before") {
  std::string output;
  const auto rows = RunScenario("door_bumped", &output);
  CheckReRegistration(output, 24.0);  // 1 cm up, 2 deg about its length: measured 0.09 mm after
  // pressing before and after the bump alike
  const auto [before, after] = PressingBeforeAfter(rows, 24.0);
  MESSAGE("pressing force: " << before << " N before the bump, " << after << " N after");
  CHECK(before > 3.0);
  CHECK(after > 3.0);
  CHECK(after < 17.0);
  CHECK(std::abs(after - before) < 2.0);
}

TEST_CASE("vision: a door pushed along its own plane is noticed by its silhouette and re-registered") {
  // 8 mm along its length: the points' median distance to the model stays ~1.3 mm (under the 3 mm
  // refit threshold); the silhouette says 8.2 mm
  std::string output;
  const auto rows = RunScenario("door_pushed", &output);
  CheckReRegistration(output, 10.0);
  CHECK(output.find("its edges 8.") != std::string::npos);
  const auto [before, after] = PressingBeforeAfter(rows, 10.0);
  MESSAGE("pressing force after the re-registration: " << after << " N");
  CHECK(after > 3.0);
  CHECK(after < 17.0);
}
