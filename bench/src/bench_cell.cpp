// One full control period of a whole cell (every plugin, {d, n}, the F/T compensation, the
// operator's site and the link, the supervisor, the controller, the log record): wall time between
// consecutive control periods of a headless run in simulated time, as RunCell executes them (so the
// figure is comparable across changes to how the period is built). The log goes to a file under
// /tmp, as a user's run would write it. And `cell --vision`: the vision cell on the wall clock with
// the GUI's render load, control periods a second, vision's checks, the render's frames.
#include <epoxy/gl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/app/scene.h"
#include "avt/plugin_host/cell_runtime.h"
#include "avt/plugin_host/discovery.h"
#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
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

int BenchCellVision(double seconds, double camera_hz, int display_stride) {
  // the vision cell on the wall clock as the GUI runs it: the cell (and vision's thread, the four
  // simulated Kinects' render threads) on a thread of its own; this thread renders the scene with
  // the cameras' cloud at 1280x720 offscreen as fast as it can (the GUI's window under Xvfb has no
  // vsync either), every point on the software default path
  auto cell = config::LoadCellConfig(std::filesystem::path(AVT_SOURCE_DIR) / "assets/cells/vision.toml");
  if (display_stride >= 0) cell.vision.display_stride = display_stride;
  const plugin_host::PluginRegistry registry;
  std::vector<std::string> cameras;
  for (auto& pc : cell.plugins) {
    if (plugin_host::PluginKind(registry, pc.plugin_id) != AVT_PLUGIN_KIND_DEPTH) continue;
    // the cell's periods are whole multiples of its base period (1 ms): 30 Hz is every 33 ms
    if (camera_hz > 0.0) pc.period_s = std::max(1.0, std::round(1000.0 / camera_hz)) / 1000.0;
    char rate[64];
    std::snprintf(rate, sizeof rate, " %.1f Hz", 1.0 / pc.period_s);
    cameras.push_back(pc.name + rate);
  }
  std::printf("cell --vision: assets/cells/vision.toml on the wall clock for %.0f s, cameras:", seconds);
  for (const auto& c : cameras) std::printf(" %s;", c.c_str());
  std::printf(" the operator's cloud %s; %u hardware threads\n",
              cell.vision.display_stride > 0 ? ("every " + std::to_string(cell.vision.display_stride) + ". pixel").c_str()
                                             : "the check's voxels",
              std::thread::hardware_concurrency());
  render::EglContext context;
  render::Renderer renderer(context.renderer().find("llvmpipe") != std::string::npos);
  app::AvScene scene(cell, &renderer);
  const render::Camera camera = render::Camera::Named("operator", scene.WorkpieceCentre());
  render::OffscreenTarget target(1280, 720);

  app::CellRunOptions options;
  options.realtime = true;
  options.duration_s = seconds;
  app::CloudExchange clouds;
  options.cloud_out = &clouds;
  std::atomic<uint64_t> periods{0};
  std::atomic<double> first_period_wall{-1.0};
  const auto t0 = std::chrono::steady_clock::now();
  app::CellFrameState shown;
  std::atomic<bool> done{false};
  options.on_period = [&](const app::CellFrameState&) {
    if (periods.fetch_add(1) == 0) {
      first_period_wall.store(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  };
  app::CellRunSummary summary;
  std::string failed;
  std::thread run([&] {
    try {
      const auto log = std::filesystem::temp_directory_path() / "avteleop-bench-cell-vision.csv";
      summary = app::RunCell(cell, options, log);
    } catch (const std::exception& e) {
      failed = e.what();
    }
    done.store(true);
  });
  shown.SetJoints(cell.robot.home);
  uint64_t frames = 0, cloud_sets = 0;
  size_t points = 0;
  while (!done.load()) {
    if (clouds.Take()) {
      renderer.SetCloud(clouds.Read());
      points = clouds.Read().size();
      ++cloud_sets;
    }
    target.Bind();
    renderer.Render(scene.MakeFrame(shown), camera, 1280, 720);
    glFinish();
    ++frames;
  }
  run.join();
  if (!failed.empty()) {
    std::fprintf(stderr, "cell --vision: %s\n", failed.c_str());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double paced = wall - std::max(0.0, first_period_wall.load());
  std::printf("control periods: %llu in %.1f s of the run's wall time: %.1f per second (100 nominal); %llu of %llu "
              "base periods began late, the worst by %.1f ms\n",
              static_cast<unsigned long long>(periods.load()), paced, periods.load() / paced,
              static_cast<unsigned long long>(summary.late_periods), static_cast<unsigned long long>(summary.loop_periods),
              summary.max_lateness_s * 1e3);
  std::printf("vision: %d frame sets checked (%.1f per second), %llu dropped while it was busy; registered at %.2f s\n",
              summary.checked_frames, summary.checked_frames / paced,
              static_cast<unsigned long long>(summary.dropped_frame_sets), summary.first_registration_s);
  std::printf("render: %llu frames at 1280x720 (%.1f FPS, cloud: %s), %llu clouds taken, the last %zu points\n",
              static_cast<unsigned long long>(frames), frames / wall, render::CloudPathName(renderer.cloud_path()),
              static_cast<unsigned long long>(cloud_sets), points);
  return 0;
}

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
