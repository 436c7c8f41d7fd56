// Ending a run early: a signal mid-contact brings the robot to a controlled stop, deactivates every
// plugin, and the log's last line says why.
#include <doctest/doctest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "avt/app/cell_run.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "test_support.h"

TEST_CASE("a stop request mid-contact: the robot decelerates to rest, the log ends with the reason") {
  const auto scenario = avt::config::LoadScenarioConfig(avt::test::SourceDir() / "assets/scenarios/experiment1_three_points.toml");
  const auto cell = avt::config::LoadCellConfig(scenario.cell);
  avt::app::CellRunOptions options;
  avt::app::ApplyScenario(scenario, &options);
  volatile std::sig_atomic_t signal = 0;
  options.stop_signal = &signal;
  double request_t = -1.0, force_at_request = 0.0;
  std::vector<double> speeds_after;
  options.on_period = [&](const avt::app::CellFrameState& s) {
    if (request_t < 0.0 && s.force > 3.0) {  // pressing the first goal: what a Ctrl-C would interrupt
      request_t = s.t;
      force_at_request = s.force;
      signal = SIGINT;
    }
  };
  const auto dir = avt::test::ScratchDir("stop_request");
  const auto summary = avt::app::RunCell(cell, options, dir / "log.csv");
  REQUIRE(request_t > 0.0);
  CHECK(summary.stopped_by_signal == SIGINT);
  CHECK(summary.simulated_s < request_t + avt::app::kStopGraceS + 0.05);  // it did not run its 95 s
  CHECK(summary.stop_rest_s >= 0.0);  // at rest (< 1 mm/s) within the grace period
  CHECK(summary.stop_rest_s < 1.0);
  // the log: every row, then the reason; the rows after the request decelerate (no jump to rest)
  std::ifstream in(dir / "log.csv");
  std::string line, last;
  while (std::getline(in, line)) last = line;
  CHECK(last.rfind("# stopped at t = ", 0) == 0);
  CHECK(last.find("SIGINT") != std::string::npos);
  CHECK(last.find("brought to rest") != std::string::npos);
  const auto rows = avt::test::ReadCsvLog(dir / "log.csv");
  double speed_prev = -1.0, max_step = 0.0;
  for (const auto& r : rows) {
    const double t = r.Number("t");
    if (t <= request_t) continue;  // the request came after that period's row
    CHECK(r["indicator"] == "stopped");
    const double v = r.Number("tool_speed");
    if (speed_prev >= 0.0) max_step = std::max(max_step, std::abs(v - speed_prev));
    speed_prev = v;
  }
  INFO("force at the request " << force_at_request << " N; largest change of tool speed between periods " << max_step);
  CHECK(max_step < 0.01);  // m/s per 10 ms: a deceleration, not a jump
  CHECK(speed_prev < 1e-3);
}

TEST_CASE("Ctrl-C on a running `avteleop run`: exit 130, the log closed with the reason, the plugins deactivated") {
  const auto dir = avt::test::ScratchDir("stop_sigint");
  const std::string log = (dir / "log.csv").string(), out = (dir / "out.txt").string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!std::freopen(out.c_str(), "w", stdout) || dup2(1, 2) < 0) _exit(99);  // one file, one offset
    execl(AVT_EXECUTABLE, AVT_EXECUTABLE, "run", "--headless", "--realtime", "--duration", "30", "--log", log.c_str(),
          static_cast<char*>(nullptr));
    _exit(98);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // running, on the wall clock
  kill(pid, SIGINT);
  int status = 0;
  const auto start = std::chrono::steady_clock::now();
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(10)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL("the run did not end within 10 s of SIGINT");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::ifstream text(out);
  const std::string printed((std::istreambuf_iterator<char>(text)), std::istreambuf_iterator<char>());
  INFO(printed);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  CHECK(printed.find("stopped by signal 2") != std::string::npos);
  std::ifstream in(log);
  std::string line, last;
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  CHECK(rows > 50);  // 1.5 s of 10 ms periods, all of them on disk
  CHECK(last.find("by SIGINT (Ctrl-C)") != std::string::npos);
  CHECK(last.find("every plugin deactivated") != std::string::npos);
}
