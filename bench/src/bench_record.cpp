// avteleop-bench record: what recording a run as MCAP (avt::record, docs/RECORDING.md) costs.
//   - size: experiment 1 and a vision scenario recorded in simulated time: MB per minute of run,
//     the messages' bytes before compression and the ratio zstd gets;
//   - the loop: the vision scenario on the wall clock (--realtime) for 30 s without and with the
//     recording: the control period's p50 / p99 / max and the periods over 15 ms (the recorder runs
//     on the journal's writer thread; the loop only pushes its record into a ring).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "bench.h"

namespace avt::bench {

namespace {

struct Result {
  app::CellRunSummary summary;
  std::vector<double> periods_s;
};

Result Run(const std::filesystem::path& scenario_file, bool realtime, double duration, const std::filesystem::path& record,
           const std::string& compression = "zstd") {
  const auto scenario = config::LoadScenarioConfig(scenario_file);
  const auto cell = config::LoadCellConfig(scenario.cell);
  app::CellRunOptions options;
  app::ApplyScenario(scenario, &options);
  options.realtime = realtime;
  if (duration > 0.0) options.duration_s = duration;
  options.record_file = record;
  options.record_compression = compression;
  options.record_attachments = {scenario.cell, scenario_file};
  Result r;
  r.periods_s.reserve(static_cast<size_t>(options.duration_s * 100.0) + 16);
  auto last = std::chrono::steady_clock::now();
  bool first = true;
  options.on_period = [&](const app::CellFrameState&) {
    const auto now = std::chrono::steady_clock::now();
    if (!first) r.periods_s.push_back(std::chrono::duration<double>(now - last).count());
    first = false;
    last = now;
  };
  r.summary = app::RunCell(cell, options, std::filesystem::temp_directory_path() / "avteleop-bench-record.csv");
  return r;
}

void Size(const char* name, const std::filesystem::path& scenario, const std::string& compression) {
  const auto file = std::filesystem::temp_directory_path() / "avteleop-bench-record.mcap";
  const auto start = std::chrono::steady_clock::now();
  const Result r = Run(scenario, false, 0.0, file, compression);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double minutes = r.summary.simulated_s / 60.0;
  std::printf("%-28s %6.1f s run: %s\n", name, r.summary.simulated_s, r.summary.record_summary.c_str());
  const double file_mb = static_cast<double>(r.summary.record_bytes) / 1e6;
  const double raw_mb = static_cast<double>(r.summary.record_message_bytes) / 1e6;
  std::printf("%-28s %s: %.2f MB per minute of run (the file), %.2f MB/min of messages before compression, "
              "ratio %.2f; %llu messages; the whole run in simulated time %.2f s of wall time\n",
              "", compression.c_str(), file_mb / minutes, raw_mb / minutes, raw_mb / std::max(1e-9, file_mb),
              static_cast<unsigned long long>(r.summary.record_messages), wall);
}

void Loop(const char* name, const std::filesystem::path& scenario, bool record) {
  const auto file = record ? std::filesystem::temp_directory_path() / "avteleop-bench-record-rt.mcap" : std::filesystem::path();
  Result r = Run(scenario, true, 30.0, file);
  auto& p = r.periods_s;
  std::sort(p.begin(), p.end());
  if (p.empty()) return;
  const auto at = [&](double q) { return p[std::min(p.size() - 1, static_cast<size_t>(q * p.size()))]; };
  const auto over = static_cast<size_t>(p.end() - std::upper_bound(p.begin(), p.end(), 0.015));
  std::printf("%-28s %s: %zu periods  p50 %.2f ms  p99 %.2f ms  max %.2f ms  over 15 ms %zu\n", name,
              record ? "recording   " : "no recording", p.size(), at(0.5) * 1e3, at(0.99) * 1e3, p.back() * 1e3, over);
}

}  // namespace

int BenchRecord() {
  std::printf("record: a run as MCAP (zstd, lz4 or uncompressed chunks of <= 1 s, ros2msg/CDR messages)\n");
  std::printf("machine: %u hardware threads\n", std::thread::hardware_concurrency());
  const std::filesystem::path scenarios = std::filesystem::path(AVT_SOURCE_DIR) / "assets/scenarios";
  for (const char* compression : {"zstd", "lz4", "none"}) Size("experiment 1", scenarios / "experiment1_three_points.toml", compression);
  for (const char* compression : {"zstd", "lz4"}) Size("vision, no intrusion", scenarios / "vision_no_intrusion.toml", compression);
  Loop("vision, no intrusion (30 s)", scenarios / "vision_no_intrusion.toml", false);
  Loop("vision, no intrusion (30 s)", scenarios / "vision_no_intrusion.toml", true);
  return 0;
}

}  // namespace avt::bench
