// The robot site on its real-hardware drivers — org.avteleop.kuka.rsi and org.avteleop.ati.netft —
// against the devices' simulators (`avteleop-sim rsi netft`, a separate process on loopback), as
// an integrator with a KR C4 and a Net F/T would run it: experiment 1 at both RSI cycles against
// the simulated cell's figures, and the faults the robot controller itself produces. The host
// starts first and waits for the controller (as it waits for RSI_ON on a real one).
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "processes.h"
#include "test_support.h"

using namespace avt::test::processes;

namespace {

// How long this machine can leave a real-time thread waiting: the CI and development VM (2 vCPUs)
// stalls as a whole now and then. Measured on an idle machine with two SCHED_FIFO 99 threads
// sleeping 1 ms for 60 s (`avteleop-bench wakeup`): worst wake-up 8.4 and 9.5 ms, 31 over 5 ms;
// in the host, RSI answers up to 18.5 ms late. A KR C4 never stalls; this simulator and this PC do.
// The cell every case here runs: the shipped one with the tolerances a stalling host needs
// (SAFETY.md): the robot silent after 10 cycles (40 ms) instead of 2, the Net F/T after 40 ms,
// watchdogs at 5 periods. With the shipped 2 cycles a stall of the VM was taken for the robot's
// stop: in experiment 1 (CI, 2026-12-17: once at 35.9 s; here 3-8 times per run), and in the
// silent-controller case (CI: a fault at 1.8 s, before the controller went quiet at 6 s). The
// two-cycle detection itself is tested without processes in tests/plugins/kuka_rsi.
constexpr double kSilenceCycles = 10.0;
constexpr double kFtSilence = 0.04;  // the Net F/T's silence window, s

// The shipped RSI cell with absolute paths (and, for 12 ms, the 12 ms cycle), in `dir`
std::string Cell(const std::filesystem::path& dir, double cycle) {
  std::string text = ReadAll(avt::test::SourceDir() / "assets/cells/kuka_rsi.toml");
  const std::string assets = (avt::test::SourceDir() / "assets").string() + "/";
  for (size_t at = text.find("\"../"); at != std::string::npos; at = text.find("\"../", at)) text.replace(at + 1, 3, assets);
  const auto at = text.find("cycle = 0.004");
  REQUIRE(at != std::string::npos);
  text.replace(at, 13, cycle == 0.004 ? "cycle = 0.004" : "cycle = 0.012");
  text.insert(text.find('\n', at) + 1, "silence_cycles = " + std::to_string(kSilenceCycles) + "\n");
  const auto ft = text.find("counts_per_force");
  REQUIRE(ft != std::string::npos);
  text.insert(ft, "silence = " + std::to_string(kFtSilence) + "\n");
  const auto safety = text.find("[safety]\n");
  REQUIRE(safety != std::string::npos);
  text.insert(safety + 9, "watchdog_periods = 5\n");  // after the plugin's 40 ms: its fault is the first word
  const auto file = dir / "kuka_rsi.toml";
  std::ofstream(file) << text;
  return file.string();
}

// Whether a UDP socket is bound to `port` on this machine (/proc/net/udp): the host's plugins are
// up and listening once RSI's port is
bool UdpBound(uint16_t port) {
  std::ifstream in("/proc/net/udp");
  char hex[8];
  std::snprintf(hex, sizeof hex, ":%04X ", port);
  for (std::string line; std::getline(in, line);) {
    const auto local = line.find(':', line.find(':') + 1);  // "sl: local_address ..."
    if (local != std::string::npos && line.compare(local, 6, hex) == 0) return true;
  }
  return false;
}

struct DriverRun {
  std::string host, sim;
  int host_status = -1, sim_status = -1;
};

// The host (`avteleop run --realtime`) on `cell` with `scenario`, then the simulators with `sim_args`
DriverRun Run(const std::filesystem::path& dir, const std::string& cell, const std::string& scenario, double duration,
              std::vector<std::string> sim_args) {
  Process host({Bin("avteleop"), "run", "--headless", "--realtime", "--cell", cell, "--scenario", scenario, "--duration",
                std::to_string(duration), "--log", (dir / "log.csv").string()},
               dir / "host.out");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!UdpBound(49152) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  REQUIRE_MESSAGE(UdpBound(49152), host.Output());  // the robot plugin listens: the controller may start
  std::vector<std::string> args = {Bin("avteleop-sim"), "--cell", cell, "--duration", std::to_string(duration + 15.0)};
  args.insert(args.end(), sim_args.begin(), sim_args.end());
  Process sim(args, dir / "sim.out");
  DriverRun r;
  r.host_status = host.Wait(duration + 40.0);
  sim.Kill(SIGTERM);
  r.sim_status = sim.Wait(10.0);
  r.host = host.Output();
  r.sim = sim.Output();
  return r;
}

uint64_t Count(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return ~0ull;
  return std::stoull(m[1].str());
}

void Experiment1(double cycle) {
  const auto dir = avt::test::ScratchDir(cycle == 0.004 ? "drivers_experiment1_4ms" : "drivers_experiment1_12ms");
  const std::string scenario = Scenario("experiment1_three_points");
  const std::string cell = Cell(dir, cycle);
  const std::vector<std::string> sim = {"rsi", "--cycle", cycle == 0.004 ? "0.004" : "0.012", "netft"};
  DriverRun run = Run(dir, cell, scenario, 95.0, sim);
  // A stall of this PC past the cell's silence window is a fault the cell must stop on, and does;
  // it says nothing of the drivers. Seen in CI (2026-12-20): the RSI thread's slowest answer 95 ms,
  // the robot-state watchdog at 27 s, on an idle machine. The evidence is the plugin's own slowest
  // answer (from the kernel's arrival stamp): past the window, the run is repeated once. The
  // window is the shorter of the plugin's silence (10 cycles) and the cell's robot-state watchdog
  // (watchdog_periods 5 x the robot plugin's period, 10 ms in the shipped cell: 50 ms): at 12 ms
  // the watchdog comes first — CI, 2026-12-20: a 70 ms stall ("slowest 70.076 ms") at 88.4 s,
  // "watchdog: robot_state stale", not repeated while the window was the silence's 120 ms.
  // The telegrams' own gap counts too (their kernel arrival stamps): ctest, 2026-12-21, 4 ms: the
  // slowest answer 9.6 ms, the loop at most 10.6 ms late, yet "robot_state stale" at 37.8 s — the
  // simulator's sender (a process on the same two cores) had gone quiet, not the driver.
  // The Net F/T's simulator is such a sender too: CI, 2026-12-21, 4 ms: "the Net F/T stopped
  // streaming (no record for 40 ms)" at 85.1 s, "watchdog: wrench not finite", the RSI answers at
  // most 33 ms late and its telegrams 16 ms apart; the simulator had sent every record (none lost),
  // late. Its evidence is the plugin's longest silence between records (kernel stamps) past the
  // cell's F/T silence (40 ms, Cell above).
  const double window_ms = std::min(kSilenceCycles * cycle, 5.0 * 0.010) * 1e3;
  const double ft_window_ms = kFtSilence * 1e3;
  std::smatch slowest, gap, quiet;
  const bool stalled_here = std::regex_search(run.host, slowest, std::regex(R"(RSI: .*slowest ([0-9.]+) ms)")) &&
                            std::stod(slowest[1].str()) > window_ms;
  const bool stalled_sender = std::regex_search(run.host, gap, std::regex(R"(RSI: .*longest gap ([0-9.]+) ms)")) &&
                              std::stod(gap[1].str()) > window_ms;
  const bool stalled_sensor = std::regex_search(run.host, quiet, std::regex(R"(Net F/T: .*longest silence ([0-9.]+) ms)")) &&
                              std::stod(quiet[1].str()) > ft_window_ms;
  if (run.host_status == 3 && (stalled_here || stalled_sender || stalled_sensor)) {
    MESSAGE("this PC stalled: the RSI thread's slowest answer " << (slowest.size() > 1 ? slowest[1].str() : "?")
            << " ms, the longest gap between telegrams " << (gap.size() > 1 ? gap[1].str() : "?") << " ms (window "
            << window_ms << " ms), the Net F/T's longest silence " << (quiet.size() > 1 ? quiet[1].str() : "?")
            << " ms (window " << ft_window_ms << " ms); the run is repeated once");
    run = Run(dir, cell, scenario, 95.0, sim);
  }
  INFO("host:\n" << run.host << "\nsimulators:\n" << run.sim);
  REQUIRE(run.host_status == 0);
  const Experiment1Figures drivers = Figures(avt::test::ReadCsvLog(dir / "log.csv"));
  const Experiment1Figures one = OneProcess(dir, scenario);
  Print(cycle == 0.004 ? "RSI 4 ms + Net F/T" : "RSI 12 ms + Net F/T", drivers);
  Print("simulated cell", one);
  // late: the controller's count (an answer not there within its window: what stops a real
  // robot); slow: the plugin's, answers over late_after = 1 ms from the kernel's arrival stamp
  const uint64_t slow = Count(run.host, R"(answers \((\d+) late)");
  const uint64_t rejected = Count(run.host, R"((\d+) rejected)");
  const uint64_t late = Count(run.sim, R"(answers, (\d+) late)");
  const uint64_t answers = Count(run.sim, R"(cycles, (\d+) answers)");
  MESSAGE("RSI: the controller counted " << late << " late answers; the plugin " << slow
                                         << " over 1 ms; rejected telegrams " << rejected);
  // the goals and the treatment as in the simulated cell. Behind RSI the robot answers later (the
  // state up to a cycle old, a command applied in the next cycle, 4 decimals of a degree) and
  // the sensor is read at 10 ms from a 1 kHz stream. The shipped cell takes Level 2's approach
  // speed from the command (fix (h)): without it, at 12 ms the tool limit-cycled ~11 mm above
  // each goal and never touched the door, at 4 ms it rested 2.2-2.8 mm above them. Measured with
  // it: 4 ms 2.13 / 2.03 / 2.65 mm, 26.6 s at 4.51 N; 12 ms 2.14 / 2.03 / 2.64 mm, 26.8 s at
  // 4.52 N; one process 1.98 / 2.01 / 1.98 mm, 28.2 s at 4.65 N
  for (int g = 0; g < 3; ++g) {
    CHECK(drivers.closest[g] < 0.0035);  // eps_d = 2 mm above each goal
    CHECK(std::abs(drivers.closest[g] - one.closest[g]) < 0.0015);
  }
  CHECK(std::abs(drivers.contact - one.contact) < 0.2 * one.contact);
  CHECK(std::abs(drivers.mean_force - one.mean_force) < 1.2);
  CHECK(drivers.min_d > 0.002 - 2e-4);
  CHECK(drivers.max_force < 17.0);
  CHECK(rejected == 0);
  // the controller's count is what stops a robot (Timeout late answers in a row); the plugin's
  // (over 1 ms) depends on the machine: 1 alone, 24 in a CI run; 233-299 with the controller
  // counting 11-14 late on a day this VM stalled (see kSilenceCycles)
  CHECK(run.sim.find("RSI stopped") == std::string::npos);
  CHECK(late * 100 < answers);
  CHECK(run.host.find("the supervisor stopped the robot") == std::string::npos);
}

}  // namespace

TEST_CASE("drivers: experiment 1 on KUKA RSI (4 ms) and a Net F/T gives the simulated cell's figures") { Experiment1(0.004); }

TEST_CASE("drivers: experiment 1 on KUKA RSI (12 ms) and a Net F/T gives the simulated cell's figures") { Experiment1(0.012); }

TEST_CASE("drivers: the controller goes quiet while engaged: the plugin's fault within its silence_cycles stops the robot") {
  const auto dir = avt::test::ScratchDir("drivers_silent");
  const std::string cell = Cell(dir, 0.004);
  const DriverRun run = Run(dir, cell, Scenario("experiment1_three_points"), 12.0, {"rsi", "--silent-after", "6", "netft"});
  INFO("host:\n" << run.host << "\nsimulators:\n" << run.sim);
  CHECK(run.host.find("the robot controller stopped sending RSI telegrams") != std::string::npos);
  CHECK(run.host.find("robot held: robot: its controller reports a fault or a stop") != std::string::npos);
  // a run whose robot faulted is not a success (issue 20: it exited 0)
  CHECK(run.host_status == 3);
  CHECK(run.host.find("error: the run had faults: ") != std::string::npos);
  CHECK(run.host.find("watchdog: robot_state device fault") != std::string::npos);
  // in the log: the last row whose joints changed, then the stop within silence_cycles and a
  // host period (40 ms + 10 ms)
  const auto rows = avt::test::ReadCsvLog(dir / "log.csv");
  double last_motion = -1.0, stopped = -1.0;
  std::string previous;
  bool engaged = false;
  for (const auto& r : rows) {
    if (r["indicator"] == "engaged") engaged = true;
    if (!engaged) continue;
    const std::string q = r["q1"] + r["q2"] + r["q3"] + r["q4"] + r["q5"] + r["q6"];
    if (stopped < 0.0 && q != previous) last_motion = r.Number("t");
    previous = q;
    if (stopped < 0.0 && r["indicator"] == "stopped") stopped = r.Number("t");
  }
  REQUIRE(engaged);
  REQUIRE(stopped > 0.0);
  MESSAGE("last new joint state at " << last_motion << " s, stopped at " << stopped << " s");
  CHECK(stopped - last_motion <= kSilenceCycles * 0.004 + 0.010 + 0.0011);
  CHECK(stopped > 5.9);
}

TEST_CASE("drivers: late answers past RSI's limit: the controller stops the robot and the host says why") {
  const auto dir = avt::test::ScratchDir("drivers_late");
  const std::string cell = Cell(dir, 0.004);
  // every telegram leaves the controller 3.8 ms into its 4 ms cycle: no answer can be in time
  const DriverRun run = Run(dir, cell, Scenario("experiment1_three_points"), 4.0,
                            {"rsi", "--late", "1:0.0038", "--timeout", "25", "netft"});
  INFO("host:\n" << run.host << "\nsimulators:\n" << run.sim);
  CHECK(run.sim.find("RSI stopped: 25 late answers in a row (the ETHERNET object's Timeout 25)") != std::string::npos);
  CHECK(run.host.find("the robot controller stopped sending RSI telegrams") != std::string::npos);
  CHECK(run.host.find("it counted 24 late answers") != std::string::npos);
  CHECK(run.host.find("robot held") != std::string::npos);
}
