// Scenarios: the scripted operator, and experiment 1 run headless as a user runs it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <vector>

#include "avt/app/scripted_operator.h"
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
  avt::app::ScriptedOperator op(script, Eigen::Vector3d::Zero());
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
std::vector<std::vector<std::string>> RunScenario(const std::string& name, std::string* output = nullptr) {
  const auto dir = avt::test::ScratchDir("scenario_" + name);
  const std::string command = std::string(AVT_EXECUTABLE) + " run --headless --scenario " +
                              (avt::test::SourceDir() / "assets/scenarios" / (name + ".toml")).string() +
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
  std::ifstream log(dir / "log.csv");
  std::string line;
  std::getline(log, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(log, line)) {
    std::vector<std::string> cells;
    std::stringstream stream(line);
    std::string cell;
    while (std::getline(stream, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    REQUIRE(cells.size() == 44);
    rows.push_back(std::move(cells));
  }
  return rows;
}

Eigen::Vector3d Column3(const std::vector<std::string>& cells, int first) {
  return {std::stod(cells[static_cast<size_t>(first)]), std::stod(cells[static_cast<size_t>(first + 1)]),
          std::stod(cells[static_cast<size_t>(first + 2)])};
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
    const Eigen::Vector3d tool = Column3(cells, 7);
    if (!cells[27].empty()) {  // after the tare: compensated forces
      const Eigen::Vector3d f = Column3(cells, 24);
      const double normal = std::stod(cells[27]);
      if (std::stod(cells[18]) > 0.01) free_max = std::max(free_max, f.norm());  // 1 cm away: no contact
      if (normal > 0.5) {
        force_sum += normal;
        force_max = std::max(force_max, normal);
        ++contact_samples;
      }
    }
    for (int g = 0; g < 3; ++g) closest[g] = std::min(closest[g], (tool - goals[g]).norm());
    min_d = std::min(min_d, std::stod(cells[18]));
    last_state = cells[34];
    // roll/pitch tracking: near the door, the tool axis along n
    if (std::stod(cells[18]) < 0.02 && cells[34] == "engaged") {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(std::stod(cells[12]), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(std::stod(cells[11]), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(std::stod(cells[10]), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const double error = std::acos(std::clamp(R.col(2).dot(Column3(cells, 19)), -1.0, 1.0)) * 180.0 / M_PI;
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
    const Eigen::Vector3d tool = Column3(cells, 7), ref = Column3(cells, 13), n = Column3(cells, 19);
    const double d = std::stod(cells[18]);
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
  // the controller's own share of the paper's 6 mm / 2.2 mm (which include a human hand)
  CHECK(max < 0.0015);
  CHECK(std::sqrt(variance) < 0.0005);
  CHECK(min_d > 0.002 - 0.0005);
}

TEST_CASE("a door misplaced by 2 cm and 3 deg: why registration matters") {
  auto max_force = [](const std::vector<std::vector<std::string>>& rows) {
    double max = 0.0;
    for (const auto& cells : rows) {
      if (!cells[27].empty()) max = std::max(max, std::stod(cells[27]));
    }
    return max;
  };
  std::string output;
  const double unregistered = max_force(RunScenario("misplaced_door_unregistered", &output));
  MESSAGE("unregistered: max pressing force " << unregistered << " N");
  // the controller keeps eps_d from the nominal door: the pad is driven ~1.5 cm into the real one
  CHECK(unregistered > 40.0);
  CHECK(output.find("the workpiece is not where the model says (register it)") != std::string::npos);
  const double registered = max_force(RunScenario("misplaced_door_registered", &output));
  MESSAGE("registered: max pressing force " << registered << " N");
  CHECK(registered < 17.0);
  CHECK(output.find("register it") == std::string::npos);
}

TEST_CASE("injected faults stop the robot smoothly, each for its reason, and it resumes after") {
  const auto rows = RunScenario("faults");
  struct Expected {
    double start;
    const char* reason;
  };
  for (const Expected& fault : {Expected{6.0, "vision data stale"}, Expected{14.0, "vision data not finite"},
                                Expected{22.0, "operator reference stale"}}) {
    INFO("fault at " << fault.start << " s");
    double stopped_after = -1.0;
    bool reason_logged = false, moving_after = false;
    for (size_t k = 1; k < rows.size(); ++k) {
      const double t = std::stod(rows[k][0]);
      double speed = 0.0;
      for (int i = 1; i <= 6; ++i) speed = std::max(speed, std::abs(std::stod(rows[k][i]) - std::stod(rows[k - 1][i])) / 0.01);
      if (t >= fault.start && t < fault.start + 2.0) {
        if (speed < 1e-4 && stopped_after < 0) stopped_after = t - fault.start;
        if (rows[k][34].find(fault.reason) != std::string::npos) reason_logged = true;
      }
      if (t > fault.start + 2.5 && t < fault.start + 4.0 && speed > 0.01) moving_after = true;
    }
    MESSAGE("stopped " << stopped_after << " s after the fault");
    CHECK(stopped_after > 0.0);
    CHECK(stopped_after < 0.5);  // detection (0.1 s max input age) plus a smooth stop
    CHECK(reason_logged);
    CHECK(moving_after);
  }
}
