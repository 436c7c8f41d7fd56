// One full control period of a whole cell (every plugin, {d, n}, the F/T compensation, the
// operator's site and the link, the supervisor, the controller, the log record): wall time between
// consecutive control periods of a headless run in simulated time, as RunCell executes them (so the
// figure is comparable across changes to how the period is built). The log goes to a file under
// /tmp, as a user's run would write it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "bench.h"

namespace avt::bench {

namespace {

void Run(const char* name, const std::filesystem::path& scenario_file) {
  const auto scenario = config::LoadScenarioConfig(scenario_file);
  const auto cell = config::LoadCellConfig(scenario.cell);
  app::CellRunOptions options;
  app::ApplyScenario(scenario, &options);
  std::vector<double> periods_ns;
  periods_ns.reserve(static_cast<size_t>(options.duration_s * 100.0) + 16);
  auto last = std::chrono::steady_clock::now();
  bool first = true;
  options.on_period = [&](const app::CellFrameState&) {
    const auto now = std::chrono::steady_clock::now();
    if (!first) periods_ns.push_back(std::chrono::duration<double, std::nano>(now - last).count());
    first = false;
    last = now;
  };
  const auto log = std::filesystem::temp_directory_path() / "avteleop-bench-cell.csv";
  const auto summary = app::RunCell(cell, options, log);
  std::sort(periods_ns.begin(), periods_ns.end());
  if (periods_ns.empty()) {
    std::printf("%-30s no control period\n", name);
    return;
  }
  const auto at = [&](double p) { return periods_ns[std::min(periods_ns.size() - 1, static_cast<size_t>(p * periods_ns.size()))]; };
  std::printf("%-30s %5zu periods  p50 %7.1f us  p99 %7.1f us  max %8.1f us  (%.1f s simulated in %.2f s wall)\n", name,
              periods_ns.size(), at(0.5) / 1e3, at(0.99) / 1e3, periods_ns.back() / 1e3, summary.simulated_s,
              summary.wall_s);
}

}  // namespace

int BenchCell() {
  std::printf("cell: one control period (10 ms of the cell: 10 base periods of 1 ms) of a headless run, wall time\n");
  std::printf("machine: %u hardware threads\n", std::thread::hardware_concurrency());
  const std::filesystem::path scenarios = std::filesystem::path(AVT_SOURCE_DIR) / "assets/scenarios";
  Run("experiment 1 (teleoperation)", scenarios / "experiment1_three_points.toml");
  Run("experiment 2 (teleoperation)", scenarios / "experiment2_profiling_path.toml");
  Run("faults (teleoperation)", scenarios / "faults.toml");
  return 0;
}

}  // namespace avt::bench
