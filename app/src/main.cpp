// avteleop: the host application's command line.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avt/app/assets.h"
#include "avt/app/cell_run.h"
#include "avt/app/gui.h"
#include "avt/app/platform.h"
#include "avt/app/reach_study.h"
#include "avt/app/report.h"
#ifdef AVT_HAVE_DDS
#include "avt/app/sites.h"
#endif
#include "avt/app/snapshot.h"
#include "avt/app/treatment_finish.h"
#include "avt/app/treatment_run.h"
#include "placement.h"
#include "avt/geometry/mesh.h"
#include "avt/treatment/treatment_map.h"
#include "avt/base/error.h"
#include "avt/base/version.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/plugin_host/conformance.h"
#include "avt/plugin_host/discovery.h"
#include "avt/mcap/mcap.h"
#include "avt/record/recording.h"
#include "avt/record/session_recorder.h"
#include "avt/app/replay.h"

namespace {

constexpr const char* kUsage = R"(usage: avteleop [COMMAND] [OPTIONS]

commands:
  run [--headless] [--cell FILE | --scenario FILE] [--out DIR] [--log FILE.csv]
      [--duration S] [--realtime] [--record-clouds DIR] [--record F.mcap]
      [--record-compression zstd|lz4|none] [--allow-faults]
      [--treatment-map F.treatment | --no-treatment-map] [--treatment-from F.treatment]
      [--finish-treatment F.treatment]
                         the main job on a cell (default: the embedded simulated cell): its
                         plugins in closed loop, in simulated time, logged to DIR/log.csv
                         (default 60 s). With a display and without --headless or a scenario it
                         opens the GUI instead (see gui).
                         A scenario (docs/SCENARIOS.md) names its cell and duration (--duration
                         overrides it; --cell runs it on another cell) and scripts the
                         operator. A cell without plugins runs the reach study instead.
                         --realtime paces the run to the wall clock. --record-clouds writes
                         every depth camera's frames to DIR/<camera>/<n>.pcd (org.avteleop.pcd
                         replays them). --record writes the run as MCAP (Foxglove opens it;
                         docs/RECORDING.md), its chunks zstd (default), lz4 or uncompressed. Exit 3 when a device or the link faulted (a
                         watchdog stopped the robot) or a plugin stopped, unless --allow-faults
                         or the scenario injects faults ([[faults]]). The treatment map
                         (docs/TREATMENT.md) is saved beside the log (LOG.treatment, or
                         --treatment-map); --treatment-from continues a saved one;
                         --finish-treatment F: the automatic mode rasters what F shows
                         under-treated in the area to treat, continuing F. (default command)
  reach [--cell FILE] [--out DIR]
                         the reach study: can the tool be put perpendicular on every part of the
                         workpiece within the joint limits?
  report LOG.csv|F.mcap [--out DIR] [--treatment-map F.treatment]
                         the figures (PNG) and numbers (summary.json, report.md) of a run's log,
                         in the manner of the paper's Figs. 9-13 and 20 (default DIR: LOG's folder);
                         of a recording, from its periods. With the run's treatment map
                         (LOG.treatment beside it, or --treatment-map): treatment.png,
                         treatment_band.png and its coverage in summary.json
  recover F.mcap [--out G.mcap]
                         a recording cut short (killed, a power cut, a full disk) rewritten whole:
                         everything up to its last valid chunk, indexed, with its summary
  snapshot [--scenario FILE | --cell FILE] [--time T] --out FILE.png [--size WxH]
           [--view NAME] [--zoom Z] [--color depth|height|distance] [--points N] [--no-legend]
           [--cloud-path splat|points] [--cloud-stride K]
           [--treatment force_time|dwell|passes|band] [--xr [--xr-validation] --out LEFT.png,RIGHT.png]
                         the AV scene at simulated time T (default 0), rendered offscreen through
                         EGL: no display or X server needed. Views: operator, front, side, top, door.
                         The cloud (N points, default 200000) is sampled from the real scene and
                         coloured by distance to the model (default), depth or height. --xr: the
                         headset's two eyes as submitted to the OpenXR runtime (XR_RUNTIME_JSON;
                         --size per eye, default the runtime's), docs/XR.md. --treatment: the
                         treatment map of the run up to T on the workpiece (docs/TREATMENT.md).
                         --cloud-path: every point splatted on the CPU (software GL's default) or
                         GL points (a GPU's; on software GL decimated to ~70 000 unless
                         --cloud-stride K says every K-th), docs/RENDERING.md.
  gui [--cell FILE] [--duration S] [--inject T:KEY[:up],...] [--screenshot F.png]
      [--screenshot-at T] [--points N] [--cloud-path splat|points] [--cloud-stride K] [--size WxH]
      [--log FILE.csv] [--record F.mcap | --no-record]
      [--record-compression zstd|lz4|none]
      [--treatment-view force_time|dwell|passes|band|off] [--treatment-map F] [--treatment-from F]
      [--xr [--xr-validation] [--xr-size WxH] [--xr-fail-after N]]
      [--station [--domain N] [--interface IF] [--peer ADDR]... [--security DIR|off] [--wait S]]
                         the desktop GUI on a cell with a haptic device (default: the
                         teleoperation cell), the simulated cell on the wall clock; the keyboard,
                         mouse or gamepad stand in for the stylus (docs/GUI.md). --xr: the
                         headset through OpenXR (docs/XR.md), the window mirroring the left eye;
                         with no runtime, the window, saying why.
                         Every session is recorded (MCAP, docs/RECORDING.md) into
                         avteleop-out/sessions/<date>-<time>.mcap, or --record F.mcap;
                         --no-record: none. The treatment map (docs/TREATMENT.md) is drawn on the
                         workpiece and saved beside the recording (or --treatment-map);
                         --treatment-from continues a saved one.
                         --station: the operator's site of a two-program run: the robot is
                         `avteleop cell`'s, over DDS (docs/DEPLOYMENT.md).
  replay F.mcap [--cell FILE] [--start T] [--speed X] [--paused] [--duration S]
         [--screenshot F.png] [--screenshot-at T] [--size WxH] [--inject ...]
                         a recording played in the GUI: the scene, the state colours, the plots
                         and the cloud as recorded, on a timeline (pause, seek, speed: space,
                         a/d, 1/2/3 or the panel). The cell is the one it was recorded on
                         (its file, if on this machine) or --cell. T: s from the recording's start.
  cell [--cell FILE | --scenario FILE] [--duration S] [--wait S] [--domain N]
       [--interface IF] [--peer ADDR]... [--security DIR|off] [--cloud-mbps M] [--log FILE.csv] [--out DIR]
       [--record F.mcap] [--record-compression zstd|lz4|none]
                         the robot's site alone (headless, on the wall clock): the devices, the
                         controller, the supervisor and vision, taking the operator's commands
                         over DDS from `avteleop station` (docs/DEPLOYMENT.md). It waits up to
                         --wait s (default 60) for the station, then runs --duration s (default:
                         the scenario's, else 60). A scenario gives the cell's side of it (the
                         workpiece's placement, objects, faults); its operator is the station's.
  station --scenario FILE [--duration S] [--wait S] [--domain N] [--interface IF]
          [--peer ADDR]... [--security DIR|off] [--record F.mcap] [--record-compression zstd|lz4|none]
                         the operator's site alone: the scenario's scripted operator at the stylus
                         (the cell's haptic device, if it has one), Eq. (10) from the cell's state,
                         commands to `avteleop cell` over DDS. --domain, --interface, --peer and
                         --security override the cell's [link] on both programs. --record: the
                         station's side as MCAP (each cell status as taken, the stylus, the
                         deadman, the haptic force).
  security init DIR [--days N] [--replace]
  security issue DIR SITE [--role cell|station|viewer] [--days N]
  security check DIR SITE
                         DDS Security for the link (docs/DEPLOYMENT.md): init makes a CA, the
                         governance, and the cell's and the station's identities and permissions
                         in DIR ([link] security = "DIR"); issue makes (or renews: rotation) one
                         site's credentials from DIR's CA — a viewer may only read the cell's
                         state; check verifies a site's files as the link will at start.
  fk [--cell FILE] Q1 .. QN
                         the tool pose p = [x y z roll pitch yaw] (m, rad) at joint values (rad)
  plugins                list the plugin files found (file, id, kind, ABI version)
  plugins check FILE [--params PARAMS.toml]
                         load one plugin file and run the conformance check (with the plugin
                         parameters of PARAMS.toml, whose keys are the parameters); exit 0 on PASS
  generate-assets [--out DIR]
                         regenerate the meshes stored under assets/ (default: the source tree's)
  version                print the version
  help                   print this text
)";

struct Args {
  std::vector<std::string> items;
  size_t next = 0;
  bool empty() const { return next >= items.size(); }
  std::string take() { return items[next++]; }
};

[[noreturn]] void UsageError(const std::string& message) {
  std::fprintf(stderr, "[avteleop] %s\n%s", message.c_str(), kUsage);
  std::exit(2);
}

std::string TakeValue(Args& args, const std::string& option) {
  if (args.empty()) UsageError(option + " needs a value");
  return args.take();
}

// --record-compression: the recording's chunks
std::string TakeCompression(Args& args, const std::string& option) {
  const std::string v = TakeValue(args, option);
  if (v != "zstd" && v != "lz4" && v != "none") UsageError(option + ": zstd, lz4 or none, not '" + v + "'");
  return v;
}

// --cloud-path: how the cloud is drawn (docs/RENDERING.md)
std::string TakeCloudPath(Args& args, const std::string& command) {
  const std::string v = TakeValue(args, "--cloud-path");
  if (v != "splat" && v != "points") UsageError(command + ": --cloud-path is splat or points, not '" + v + "'");
  return v;
}

double TakeNumber(Args& args, const std::string& option, double lo, double hi) {
  const std::string value = TakeValue(args, option);
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !(x >= lo && x <= hi)) {
    UsageError(option + " needs a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" + value + "'");
  }
  return x;
}

int Snapshot(Args& args) {
  avt::app::SnapshotOptions o;
  std::string out;
  bool sized = false;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--scenario") o.scenario = TakeValue(args, a);
    else if (a == "--cell") o.cell = TakeValue(args, a);
    else if (a == "--time") o.time = TakeNumber(args, a, 0.0, 3600.0);
    else if (a == "--out") out = TakeValue(args, a);
    else if (a == "--view") o.view = TakeValue(args, a);
    else if (a == "--zoom") o.zoom = TakeNumber(args, a, 0.1, 100.0);
    else if (a == "--points") o.cloud_points = static_cast<size_t>(TakeNumber(args, a, 0.0, 5e6));
    else if (a == "--cloud-path") o.cloud_path = TakeCloudPath(args, "snapshot");
    else if (a == "--cloud-stride") o.cloud_stride = static_cast<int>(TakeNumber(args, a, 1.0, 1e6));
    else if (a == "--no-legend") o.legend = false;
    else if (a == "--treatment") o.treatment = TakeValue(args, a);
    else if (a == "--xr") o.xr = true;
    else if (a == "--xr-validation") o.xr = o.xr_validation = true;
    else if (a == "--size") {
      sized = true;
      const std::string v = TakeValue(args, a);
      if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 16 || o.height < 16 ||
          o.width > 8192 || o.height > 8192) {
        UsageError("snapshot: --size needs WIDTHxHEIGHT (16..8192), not '" + v + "'");
      }
    } else if (a == "--color") {
      const std::string v = TakeValue(args, a);
      if (v == "depth") o.coloring = avt::render::CloudColoring::kDepth;
      else if (v == "height") o.coloring = avt::render::CloudColoring::kHeight;
      else if (v == "distance") o.coloring = avt::render::CloudColoring::kDistanceToModel;
      else UsageError("snapshot: --color is depth, height or distance, not '" + v + "'");
    } else {
      UsageError("snapshot: unknown option '" + a + "'");
    }
  }
  if (out.empty()) UsageError("snapshot: --out FILE.png is required");
  if (o.xr) {
    const size_t comma = out.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == out.size()) {
      UsageError("snapshot --xr: --out needs the two eyes' files, LEFT.png,RIGHT.png (not '" + out + "')");
    }
    o.right_png = out.substr(comma + 1);
    out = out.substr(0, comma);
    if (!sized) o.width = o.height = 0;  // the runtime's recommended size
  }
  const auto r = avt::app::Snapshot(o, out);
  if (o.xr) {
    std::printf("[avteleop] snapshot --xr at %.3f s: %s, %s, %dx%d per eye, rendered by %s after %d frame(s)%s: %s, %s\n",
                r.time, r.xr_runtime.c_str(), r.xr_system.c_str(), r.eye_width, r.eye_height, r.renderer.c_str(),
                r.xr_frames, o.xr_validation ? (r.xr_errors ? ", VALIDATION ERRORS" : ", no validation error") : "",
                out.c_str(), o.right_png.c_str());
    return r.xr_errors ? 1 : 0;
  }
  std::printf("[avteleop] snapshot at %.3f s (%s view, %dx%d) rendered by %s, the %s cloud of %zu points: %s\n", r.time,
              o.view.c_str(), o.width, o.height, r.renderer.c_str(), r.camera_cloud ? "cameras'" : "sampled",
              r.cloud_points, out.c_str());
  return 0;
}

// Ctrl-C, SIGTERM, SIGHUP during a run: the first asks the cell for a controlled stop (RunCell
// watches g_stop_signal); a second exits at once.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int signal) {
  if (g_stop_signal != 0) _exit(128 + signal);
  g_stop_signal = signal;
  static const char kText[] = "\n[avteleop] stopping the robot (press Ctrl-C again to quit at once)\n";
  [[maybe_unused]] const ssize_t written = write(2, kText, sizeof kText - 1);
}

void WatchStopSignals() {
  struct sigaction action {};
  action.sa_handler = &OnStopSignal;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
}

// A new session file in avteleop-out/sessions/ (the GUI records every session by default): the
// local time it started, e.g. 20261220-141503.mcap (-2, -3, ... when taken)
std::filesystem::path NewSessionFile() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  const std::filesystem::path dir = std::filesystem::path("avteleop-out") / "sessions";
  std::filesystem::path file = dir / (std::string(stamp) + ".mcap");
  for (int k = 2; std::filesystem::exists(file); ++k) file = dir / (std::string(stamp) + "-" + std::to_string(k) + ".mcap");
  return file;
}

// `avteleop gui` and `avteleop replay F.mcap` (replay set: the recording instead of a cell)
int Gui(Args& args, const std::string& cell_default, const std::string& replay_file = std::string()) {
  avt::app::GuiOptions o;
  o.cell = cell_default;
  int width = 1280, height = 720;
  bool xr = false, station = false, record = replay_file.empty();
  avt::app::ReplayControl replay;
  bool cell_given = false;
#ifdef AVT_HAVE_DDS
  avt::app::SiteRunOptions site;
#endif
  while (!args.empty()) {
    const std::string a = args.take();
#ifdef AVT_HAVE_DDS
    if (a == "--station") {
      station = true;
      continue;
    }
    if (station && a == "--wait") {
      site.wait_s = TakeNumber(args, a, 0.0, 86400.0);
      continue;
    }
    if (station && a == "--domain") {
      site.link.domain = static_cast<int>(TakeNumber(args, a, 0.0, 232.0));
      continue;
    }
    if (station && a == "--interface") {
      site.link.interface = TakeValue(args, a);
      continue;
    }
    if (station && a == "--peer") {
      site.link.peers.push_back(TakeValue(args, a));
      continue;
    }
    if (station && a == "--security") {
      site.link.security = TakeValue(args, a);
      continue;
    }
#endif
    if (a == "--cell") {
      o.cell = TakeValue(args, a);
      cell_given = true;
    } else if (a == "--duration") o.duration = TakeNumber(args, a, 0.1, 36000.0);
    else if (a == "--record" && replay_file.empty()) o.record_file = TakeValue(args, a);
    else if (a == "--record-compression" && replay_file.empty()) o.record_compression = TakeCompression(args, a);
    else if (a == "--no-record" && replay_file.empty()) record = false;
    else if (a == "--speed" && !replay_file.empty()) replay.speed = TakeNumber(args, a, 0.01, 100.0);
    else if (a == "--start" && !replay_file.empty()) replay.position = TakeNumber(args, a, 0.0, 1e7);
    else if (a == "--paused" && !replay_file.empty()) replay.paused = true;
    else if (a == "--inject") {
      try {
        o.inject = avt::app::ParseInjection(TakeValue(args, a));
      } catch (const std::exception& e) {
        UsageError(std::string("gui: ") + e.what());
      }
    } else if (a == "--screenshot") o.screenshot = TakeValue(args, a);
    else if (a == "--screenshot-at") o.screenshot_at = TakeNumber(args, a, 0.0, 36000.0);
    else if (a == "--points") o.cloud_points = static_cast<size_t>(TakeNumber(args, a, 0.0, 5e6));
    else if (a == "--cloud-path") o.cloud_path = TakeCloudPath(args, "gui");
    else if (a == "--cloud-stride") o.cloud_stride = static_cast<int>(TakeNumber(args, a, 1.0, 1e6));
    else if (a == "--log") o.log = TakeValue(args, a);
    else if (a == "--treatment-view") o.treatment_view = TakeValue(args, a);
    else if (a == "--treatment-map" && replay_file.empty()) o.treatment_file = TakeValue(args, a);
    else if (a == "--treatment-from" && replay_file.empty()) o.treatment_from = TakeValue(args, a);
    else if (a == "--xr") xr = true;
    else if (a == "--xr-validation") xr = o.xr_validation = true;
    else if (a == "--xr-fail-after") o.xr_fail_after_frames = static_cast<int>(TakeNumber(args, a, 0.0, 1e7));
    else if (a == "--xr-size") {
      const std::string v = TakeValue(args, a);
      if (std::sscanf(v.c_str(), "%dx%d", &o.xr_eye_width, &o.xr_eye_height) != 2 || o.xr_eye_width < 16 || o.xr_eye_height < 16) {
        UsageError("gui: --xr-size needs WIDTHxHEIGHT per eye (at least 16x16), not '" + v + "'");
      }
    } else if (a == "--size") {
      const std::string v = TakeValue(args, a);
      if (std::sscanf(v.c_str(), "%dx%d", &width, &height) != 2 || width < 320 || height < 240) {
        UsageError("gui: --size needs WIDTHxHEIGHT (at least 320x240), not '" + v + "'");
      }
    } else {
      UsageError("gui: unknown option '" + a + "'");
    }
  }
  o.xr = xr;
  avt::record::Recording recording;
  if (!replay_file.empty()) {  // the recording, and the cell it was made on (or --cell)
    std::string error;
    if (!avt::record::LoadRecording(replay_file, &recording, &error)) throw avt::ConfigError(replay_file, "", error);
    if (!cell_given) {
      if (recording.cell_file.empty() || !std::filesystem::exists(recording.cell_file)) {
        throw avt::ConfigError(replay_file, "",
                               "the cell it was recorded on ('" + recording.cell_name + "', " +
                                   (recording.cell_file.empty() ? std::string("no file named") : recording.cell_file.string()) +
                                   ") is not on this machine: give it with --cell FILE");
      }
      o.cell = recording.cell_file;
    }
    replay.file = replay_file;
    replay.note = recording.note;
    replay.start = recording.start();
    replay.end = recording.end();
    replay.recording = &recording;
    replay.position = std::clamp(replay.position.load() + recording.start(), recording.start(), recording.end());
    o.replay = &replay;
    o.backend = [&](avt::app::LiveOperator* live, const std::function<void(const avt::app::CellFrameState&)>& on_period,
                    avt::app::CloudExchange* cloud) { avt::app::PlayRecording(recording, &replay, *live, on_period, cloud); };
    std::printf("[avteleop] replay %s: %zu periods, %.2f-%.2f s, %zu clouds, %zu events, cell '%s' (%s)%s%s\n",
                replay_file.c_str(), recording.periods.size(), replay.start, replay.end, recording.clouds.size(),
                recording.events.size(), recording.cell_name.c_str(), o.cell.c_str(), recording.note.empty() ? "" : "; ",
                recording.note.c_str());
    std::fflush(stdout);
  }
#ifdef AVT_HAVE_DDS
  std::optional<avt::config::CellConfig> station_cell;
  if (station) {  // the operator's site of a two-program run: the robot is `avteleop cell`'s
    station_cell = avt::config::LoadCellConfig(o.cell.empty() ? avt::config::DefaultCellConfigPath().parent_path() /
                                                                    "teleoperation.toml"
                                                              : o.cell);
    if (!o.log.empty()) UsageError("gui --station: the log is the cell's (avteleop cell --log)");
    {  // the link's options now, so that a bad [link] is said before the window opens; the panel says if it is secured
      const auto lo = avt::app::SiteLinkOptions(*station_cell, site.link, avt::link::Role::kStation);
      o.link_secured = lo.security.has_value();
      o.link_note = lo.security ? "link: secured (DDS Security, " + avt::link::CertificateSubject(lo.security->certificate) + ")"
                                : "link: NOT SECURED - anyone on this network can command the robot";
    }
    site.duration_s = o.duration > 0.0 ? o.duration + 1.0 : 86400.0;
    site.stop_signal = &g_stop_signal;
    o.backend = [&](avt::app::LiveOperator* live, const std::function<void(const avt::app::CellFrameState&)>& on_period,
                    avt::app::CloudExchange* cloud) {
      const auto s = avt::app::RunStation(*station_cell, nullptr, site, live, on_period, cloud);
      std::printf("[avteleop] station: %llu commands sent, %llu cell statuses taken, the cell restarted %d time(s), "
                  "silent %d time(s)\n", static_cast<unsigned long long>(s.commands_sent),
                  static_cast<unsigned long long>(s.statuses_received), s.cell_restarts, s.silences);
      if (!s.record_summary.empty()) {
        std::fprintf(s.record_error.empty() ? stdout : stderr, "[avteleop] station: %s%s\n",
                     s.record_error.empty() ? "" : "error: ", s.record_summary.c_str());
      }
    };
  }
#else
  if (station) UsageError("gui --station: this build has no DDS link (Cyclone DDS)");
#endif
  if (record && o.record_file.empty()) o.record_file = NewSessionFile();
  if (!record) o.record_file.clear();
#ifdef AVT_HAVE_DDS
  if (station) {  // the station's side of the session (the cell records its own: avteleop cell --record)
    site.record_file = o.record_file;
    site.record_compression = o.record_compression;
  }
#endif
  if (!o.record_file.empty()) {
    std::printf("[avteleop] gui: recording the session to %s (--no-record: none)\n", o.record_file.c_str());
    std::fflush(stdout);
  }
  // the treatment map beside the session's recording (or --treatment-map)
  if (o.treatment_file.empty() && !o.record_file.empty() && o.replay == nullptr && !station) {
    o.treatment_file = std::filesystem::path(o.record_file).replace_extension(".treatment");
  }
  auto platform = avt::app::MakeGlfwPlatform(width, height, "avteleop");
  const auto r = avt::app::RunGui(*platform, o);
  std::printf("[avteleop] gui: %d frames in %.1f s (%.1f FPS) on %s; simulated %.2f s; state at the end: %s\n",
              r.frames, r.seconds, r.frames / std::max(1e-3, r.seconds), r.platform.c_str(), r.simulated_s,
              r.last_state.c_str());
  if (r.camera_clouds > 0) std::printf("[avteleop] gui: %d clouds from the cell's cameras shown\n", r.camera_clouds);
  if (!r.record_summary.empty()) {
    std::fprintf(r.record_error.empty() ? stdout : stderr, "[avteleop] %s%s\n", r.record_error.empty() ? "" : "error: ",
                 r.record_summary.c_str());
  }
  if (o.replay) std::printf("[avteleop] replay: stopped at %.2f s of %.2f s\n", replay.position.load(), replay.end);
  if (r.has_treatment) {
    std::printf("[avteleop] gui: treatment map: %.1f %% treated, within the band %.1f %%, under %.1f %%, over %.1f %% "
                "(%zu elements drawn)%s%s\n", 100.0 * r.treatment.treated, 100.0 * r.treatment.within,
                100.0 * r.treatment.under, 100.0 * r.treatment.over, r.treatment_drawn,
                r.treatment_file.empty() ? "" : "; saved to ", r.treatment_file.c_str());
  }
  if (!r.treatment_error.empty()) std::fprintf(stderr, "[avteleop] error: %s\n", r.treatment_error.c_str());
  if (o.xr && r.xr_frames > 0) {
    std::printf("[avteleop] gui --xr: %d headset frames (%d drawn), %d missed, longest xrWaitFrame %.1f ms%s\n", r.xr_frames,
                r.xr_rendered, r.xr_missed, r.xr_max_wait_ms,
                o.xr_validation ? (r.xr_validation_errors ? "; VALIDATION ERRORS" : "; no validation error") : "");
  }
  if (!o.screenshot.empty()) {
    if (std::filesystem::exists(o.screenshot)) {
      std::printf("[avteleop] screenshot: %s\n", o.screenshot.c_str());
    } else {
      std::printf("[avteleop] warning: no screenshot taken (--screenshot-at past the run's end?): %s\n", o.screenshot.c_str());
    }
  }
  return r.record_error.empty() ? 0 : 1;  // the session ran; its recording is not whole
}

int Reach(const std::string& cell_file, const std::string& out_dir) {
  const auto cell = avt::config::LoadCellConfig(cell_file);
  std::printf("[avteleop] cell '%s' (%s): reach study\n", cell.name.c_str(), cell_file.c_str());
  const auto summary = avt::app::RunReachStudy(cell, {}, out_dir);
  std::printf("[avteleop] reach study: tool perpendicular on %d of %d surface samples of %s\n",
              summary.reachable, summary.samples, cell.workpiece.mesh.filename().c_str());
  std::printf("[avteleop] outputs: %s\n[avteleop]          %s\n", summary.csv.c_str(), summary.json.c_str());
  return 0;
}


// The run's summary on stdout (problems on stderr); the exit code of the run.
// allow_faults: the faults of the run are expected (--allow-faults, a scenario's [[faults]]);
// otherwise a device's or a link's fault, or a plugin instance that stopped, makes the exit code 3.
int PrintRunSummary(const avt::app::CellRunSummary& summary, const std::string& record_dir, bool allow_faults = true) {
  std::printf("[avteleop] ran %.2f s simulated in %.2f s: %d control periods, automatic %.2f s, held %.2f s, "
              "closest approach %.2f mm\n",
              summary.simulated_s, summary.wall_s, summary.rows, summary.automatic_s, summary.holding_s,
              summary.min_distance_m * 1e3);
  if (summary.max_force_n > 0.0) std::printf("[avteleop] largest pressing force %.1f N\n", summary.max_force_n);
  if (summary.stops > 0) {
    std::printf("[avteleop] the supervisor stopped the robot %d time(s), %d of them for a collision (docs/SAFETY.md)\n",
                summary.stops, summary.collisions);
  }
  if (summary.max_force_n > 17.0) {
    std::printf("[avteleop] warning: the tool pressed %.1f N, above the 17 N an expert applies: a collision, or "
                "the workpiece is not where the model says (register it)\n", summary.max_force_n);
  }
  if (summary.registrations > 0) {
    std::printf("[avteleop] vision registered the workpiece %d time(s) (first at %.2f s, the last took %.2f s): at the "
                "end %.2f mm / %.3f deg from where it really is\n", summary.registrations, summary.first_registration_s,
                summary.registration_wall_s, summary.registration_error_m * 1e3,
                summary.registration_error_rad * 180.0 / M_PI);
  }
  if (summary.checked_frames > 0) {
    std::printf("[avteleop] vision checked %d frame sets for intrusions: %d with one (first at %.2f s), largest "
                "unexplained cluster %zu points; the slowest check took %.0f ms\n", summary.checked_frames,
                summary.intrusion_frames, summary.first_intrusion_s, summary.largest_unexplained_cluster,
                summary.max_check_wall_s * 1e3);
  }
  if (summary.degraded_fit_checks > 0) {
    std::printf("[avteleop] vision found the workpiece's fit degraded in %d check(s), first at %.2f s\n",
                summary.degraded_fit_checks, summary.first_degraded_s);
  }
  if (summary.dropped_frame_sets > 0) {
    std::printf("[avteleop] %llu camera frame sets arrived while the vision thread was busy (dropped)\n",
                static_cast<unsigned long long>(summary.dropped_frame_sets));
  }
  if (summary.recorded_frames > 0) {
    std::printf("[avteleop] recorded %d depth frames to %s (PCD)\n", summary.recorded_frames, record_dir.c_str());
  }
  for (const auto& e : summary.ended_instances) std::printf("[avteleop] ended (its stream's normal end): %s\n", e.c_str());
  if (!summary.overruns.empty()) {
    std::string all;
    for (const auto& o : summary.overruns) all += (all.empty() ? "" : "; ") + o;
    std::printf("[avteleop] plugin calls over their period (%s): %s\n",
                summary.wall_clock ? "wall time" : "their CPU time, counted only in simulated time",
                all.c_str());
  }
  if (summary.late_periods > 0) {
    std::fprintf(stderr, "[avteleop] warning: the loop fell behind real time: %llu of its %llu periods (%.1f ms each) "
                         "began more than one period late, the worst by %.1f ms: this machine is too slow or too "
                         "loaded for this cell on the wall clock\n", static_cast<unsigned long long>(summary.late_periods),
                 static_cast<unsigned long long>(summary.loop_periods), summary.loop_period_s * 1e3,
                 summary.max_lateness_s * 1e3);
  }
  if (summary.stopped_by_signal) {
    std::fprintf(stderr, "[avteleop] stopped by signal %d at %.2f s: the robot %s, every plugin deactivated, the log closed\n",
                 summary.stopped_by_signal, summary.simulated_s,
                 summary.stop_rest_s >= 0.0 ? "at rest" : "still moving when the grace period ended");
  }
  if (summary.has_treatment) {
    const auto& c = summary.treatment;
    std::printf("[avteleop] treatment map: %s %.4f m2, %.1f %% treated; %s within %.2f %s +- %.0f %%: %.1f %%, under "
                "%.1f %%, over %.1f %%%s%s\n",
                summary.treatment_has_area ? "area to treat" : "whole workpiece", c.area_m2, 100.0 * c.treated,
                avt::treatment::QuantityLabel(summary.treatment_quantity), summary.treatment_target,
                avt::treatment::QuantityUnit(summary.treatment_quantity), 100.0 * summary.treatment_band,
                100.0 * c.within, 100.0 * c.under, 100.0 * c.over, summary.treatment_file.empty() ? "" : "; saved to ",
                summary.treatment_file.string().c_str());
    if (c.treated_m2 > 0.0) {
      std::printf("[avteleop] treatment map: of the %.1f cm2 treated, %.1f %% within the band, %.1f %% under, %.1f %% over\n",
                  1e4 * c.treated_m2, 100.0 * c.treated_within, 100.0 * c.treated_under, 100.0 * c.treated_over);
    }
  }
  if (!summary.treatment_error.empty()) {  // the run and its log are whole; the map can be rebuilt from a recording
    std::fprintf(stderr, "[avteleop] error: the treatment map was not saved: %s\n", summary.treatment_error.c_str());
  }
  if (!summary.record_summary.empty()) {
    std::fprintf(summary.record_error.empty() ? stdout : stderr, "[avteleop] %s%s\n",
                 summary.record_error.empty() ? "" : "error: ", summary.record_summary.c_str());
  }
  if (!summary.log_error.empty()) {  // the robot's run was unaffected; the record of it is not whole
    std::fprintf(stderr, "[avteleop] error: the log is incomplete (%d of %d control periods written): %s\n",
                 summary.log_rows, summary.rows, summary.log_error.c_str());
    return 1;
  }
  if (!summary.record_error.empty() || !summary.treatment_error.empty()) return 1;  // the same for the recording, the map
  std::printf("[avteleop] outputs: %s\n", summary.log.c_str());
  if (summary.stopped_by_signal) return 128 + summary.stopped_by_signal;
  const bool faulted = summary.faults > 0 || !summary.stopped_instances.empty();
  if (faulted) {
    std::string what;
    if (summary.faults > 0) {
      char text[200];
      std::snprintf(text, sizeof text, "%d stop(s) for a fault, the first at %.3f s: %s", summary.faults,
                    summary.first_fault_s, summary.first_fault.c_str());
      what = text;
    }
    for (const auto& s : summary.stopped_instances) what += (what.empty() ? "plugin stopped: " : "; plugin stopped: ") + s;
    if (allow_faults) {
      std::printf("[avteleop] faults (expected): %s\n", what.c_str());
    } else {
      std::fprintf(stderr, "[avteleop] error: the run had faults: %s; exit code 3 (--allow-faults when they are "
                           "expected; a scenario's [[faults]] are)\n", what.c_str());
      return 3;
    }
  }
  return 0;
}

int Run(Args& args, bool reach_only) {
  std::string cell_file = avt::config::DefaultCellConfigPath().string();
  std::string out_dir = reach_only ? "avteleop-out/reach" : "avteleop-out/headless-demo";
  double duration = 60.0;
  bool duration_given = false;
  std::string scenario_file, log_file, record_dir, record_file, record_compression = "zstd";
  std::string treatment_file, treatment_from, finish_file;
  bool no_treatment_file = false;
  bool realtime = false;
  bool headless = false;
  bool cell_given = false;
  bool allow_faults = false;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--headless" && !reach_only) {
      headless = true;
      continue;
    }
    if (a == "--cell") cell_given = true;
    if (a == "--cell") cell_file = TakeValue(args, a);
    else if (a == "--scenario" && !reach_only) scenario_file = TakeValue(args, a);
    else if (a == "--log" && !reach_only) log_file = TakeValue(args, a);
    else if (a == "--realtime" && !reach_only) realtime = true;
    else if (a == "--record-clouds" && !reach_only) record_dir = TakeValue(args, a);
    else if (a == "--record" && !reach_only) record_file = TakeValue(args, a);
    else if (a == "--record-compression" && !reach_only) record_compression = TakeCompression(args, a);
    else if (a == "--allow-faults" && !reach_only) allow_faults = true;
    else if (a == "--treatment-map" && !reach_only) treatment_file = TakeValue(args, a);
    else if (a == "--treatment-from" && !reach_only) treatment_from = TakeValue(args, a);
    else if (a == "--no-treatment-map" && !reach_only) no_treatment_file = true;
    else if (a == "--finish-treatment" && !reach_only) finish_file = TakeValue(args, a);
    else if (a == "--out") out_dir = TakeValue(args, a);
    else if (a == "--duration" && !reach_only) {
      const std::string value = TakeValue(args, a);
      char* end = nullptr;
      duration = std::strtod(value.c_str(), &end);
      duration_given = true;
      if (end == value.c_str() || *end != '\0' || !(duration > 0.0) || duration > 3600.0) {
        UsageError("run: --duration needs a number of seconds in (0, 3600]");
      }
    } else {
      UsageError(std::string(reach_only ? "reach" : "run") + ": unknown option '" + a + "'");
    }
  }
  if (reach_only) return Reach(cell_file, out_dir);
  const char* display = std::getenv("DISPLAY");
  if (display && *display && !headless && scenario_file.empty()) {
    std::printf("[avteleop] a display is there: the GUI (avteleop run --headless for the headless job)\n");
    Args none;
    return Gui(none, cell_given ? cell_file : std::string());
  }
  avt::app::CellRunOptions options;
  avt::config::ScenarioConfig scenario;
  if (!scenario_file.empty()) {
    scenario = avt::config::LoadScenarioConfig(scenario_file);
    // --cell runs the scenario's operator on another cell (e.g. the real-hardware one)
    if (!cell_given) cell_file = scenario.cell.string();
    if (!duration_given) duration = scenario.duration;  // --duration shortens (or lengthens) a scenario
    ApplyScenario(scenario, &options);
    if (scenario.misplaced) {
      std::printf("[avteleop] the workpiece is misplaced by [%.3f %.3f %.3f] m, [%.2f %.2f %.2f] deg; %s\n",
                  scenario.misplacement.offset_xyz[0], scenario.misplacement.offset_xyz[1],
                  scenario.misplacement.offset_xyz[2], scenario.misplacement.offset_rpy[0] * 57.29578,
                  scenario.misplacement.offset_rpy[1] * 57.29578, scenario.misplacement.offset_rpy[2] * 57.29578,
                  scenario.misplacement.registered ? "vision registers it before the task"
                                                   : "vision starts from the nominal model (not registered)");
    }
    std::printf("[avteleop] scenario '%s' (%s)\n", scenario.name.c_str(), scenario_file.c_str());
  }
  auto cell = avt::config::LoadCellConfig(cell_file);
  if (!finish_file.empty()) {  // the automatic mode finishes what the saved map shows under-treated
    if (!scenario_file.empty()) UsageError("run: --finish-treatment drives the automatic mode: no scenario");
    if (!treatment_from.empty()) UsageError("run: --finish-treatment continues its own map (no --treatment-from)");
    const auto mesh = avt::geometry::LoadMesh(cell.workpiece.mesh);
    avt::treatment::TreatmentMap map(mesh, avt::app::TreatmentParamsOf(cell));
    map.Load(finish_file);
    const auto plan = avt::app::PlanFinish(map, mesh, avt::app::ToIsometry(cell.workpiece.X_BO));
    cell = avt::app::WithFinishPath(cell, plan);
    treatment_from = finish_file;
    if (!duration_given) duration = plan.duration_s;
    std::printf("[avteleop] finishing %s: %.1f cm2 under-treated in the area; %d rows %.1f mm apart, %.2f m at %.1f mm/s "
                "for %.1f N (~%.0f s)\n", finish_file.c_str(), 1e4 * plan.under_m2, plan.rows, 1e3 * plan.spacing,
                plan.length_m, 1e3 * plan.speed, plan.force_n, plan.duration_s);
  }
  if (cell.plugins.empty()) {  // a truncated cell ran the reach study instead, silently
    throw avt::ConfigError(cell_file, "plugins",
                           "the cell has no [plugins.*]: a run needs a robot and a controller plugin "
                           "(`avteleop reach --cell FILE` studies a cell's reach without plugins)");
  }
  std::printf("[avteleop] cell '%s' (%s): %zu plugins, %.1f s of simulated time\n", cell.name.c_str(),
              cell_file.c_str(), cell.plugins.size(), duration);
  options.duration_s = duration;
  options.realtime = realtime;
  options.record_dir = record_dir;
  options.record_file = record_file;
  options.record_compression = record_compression;
  options.record_attachments = {cell_file};
  if (!scenario_file.empty()) options.record_attachments.push_back(scenario_file);
  options.stop_signal = &g_stop_signal;
  WatchStopSignals();
  const std::filesystem::path log =
      log_file.empty() ? std::filesystem::path(out_dir) / "log.csv" : std::filesystem::path(log_file);
  // the treatment map beside the log (e1.csv: e1.treatment), where `avteleop report` finds it
  if (!no_treatment_file && cell.treatment.enabled) {
    options.treatment_file = treatment_file.empty() ? std::filesystem::path(log).replace_extension(".treatment")
                                                    : std::filesystem::path(treatment_file);
  }
  options.treatment_from = treatment_from;
  const auto summary = avt::app::RunCell(cell, options, log);
  return PrintRunSummary(summary, record_dir, allow_faults || (options.faults && !options.faults->empty()));
}

#ifdef AVT_HAVE_DDS
// `avteleop cell` and `avteleop station`
int Site(Args& args, bool station) {
  const char* name = station ? "station" : "cell";
  std::string cell_file = avt::config::DefaultCellConfigPath().string(), scenario_file, log_file;
  std::string out_dir = "avteleop-out/cell";
  avt::app::SiteRunOptions site;
  std::string record_file, record_compression = "zstd";
  bool duration_given = false;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--cell" && !station) cell_file = TakeValue(args, a);
    else if (a == "--scenario") scenario_file = TakeValue(args, a);
    else if (a == "--log" && !station) log_file = TakeValue(args, a);
    else if (a == "--out" && !station) out_dir = TakeValue(args, a);
    else if (a == "--duration") {
      site.duration_s = TakeNumber(args, a, 0.001, 86400.0);
      duration_given = true;
    } else if (a == "--wait") site.wait_s = TakeNumber(args, a, 0.0, 86400.0);
    else if (a == "--domain") site.link.domain = static_cast<int>(TakeNumber(args, a, 0.0, 232.0));
    else if (a == "--interface") site.link.interface = TakeValue(args, a);
    else if (a == "--peer") site.link.peers.push_back(TakeValue(args, a));
    else if (a == "--cloud-mbps" && !station) site.link.cloud_mbps = TakeNumber(args, a, 0.0, 10000.0);
    else if (a == "--security") site.link.security = TakeValue(args, a);
    else if (a == "--record") record_file = TakeValue(args, a);
    else if (a == "--record-compression") record_compression = TakeCompression(args, a);
    else UsageError(std::string(name) + ": unknown option '" + a + "'");
  }
  if (station && scenario_file.empty()) {
    UsageError("station: --scenario FILE is required (its scripted operator is at the stylus; the station's GUI is "
               "not built yet)");
  }
  avt::config::ScenarioConfig scenario;
  avt::app::CellRunOptions options;
  if (!scenario_file.empty()) {
    scenario = avt::config::LoadScenarioConfig(scenario_file);
    cell_file = scenario.cell.string();
    if (!duration_given) site.duration_s = scenario.duration;
    avt::app::ApplyScenario(scenario, &options);
    std::printf("[avteleop] %s: scenario '%s' (%s)\n", name, scenario.name.c_str(), scenario_file.c_str());
  }
  const auto cell = avt::config::LoadCellConfig(cell_file);
  if (cell.plugins.empty()) {
    throw avt::ConfigError(cell_file, "plugins", "the cell has no [plugins.*]: a site runs the cell's plugins");
  }
  site.stop_signal = &g_stop_signal;
  WatchStopSignals();
  if (station) {
    if (!scenario.has_operator) {
      throw avt::ConfigError(scenario_file, "operator", "the station needs the scenario's [operator] script");
    }
    site.record_file = record_file;
    site.record_compression = record_compression;
    site.record_attachments = {cell_file, scenario_file};
    const auto s = avt::app::RunStation(cell, &scenario.operator_script, site);
    std::printf("[avteleop] station: ran %.2f s: %llu commands sent, %llu cell statuses taken (%llu rejected), the cell "
                "restarted %d time(s), silent %d time(s) (longest %.3f s), largest haptic force %.2f N\n",
                s.wall_s, static_cast<unsigned long long>(s.commands_sent),
                static_cast<unsigned long long>(s.statuses_received), static_cast<unsigned long long>(s.statuses_rejected),
                s.cell_restarts, s.silences, s.longest_silence_s, s.max_haptic_n);
    std::printf("[avteleop] station: the cell's statuses' delay (its wall clock to ours): p50 %.2f ms, p99 %.2f ms, max "
                "%.2f ms over %zu\n", s.status_delay.p50_s * 1e3, s.status_delay.p99_s * 1e3, s.status_delay.max_s * 1e3,
                s.status_delay.samples);
    if (s.clouds > 0 || s.cloud_chunks_lost > 0) {
      std::printf("[avteleop] station: %llu clouds from the cell's cameras, %.0f points each on average, %llu chunks lost\n",
                  static_cast<unsigned long long>(s.clouds), s.clouds ? static_cast<double>(s.cloud_points) / s.clouds : 0.0,
                  static_cast<unsigned long long>(s.cloud_chunks_lost));
    }
    if (!s.record_summary.empty()) {
      std::fprintf(s.record_error.empty() ? stdout : stderr, "[avteleop] station: %s%s\n",
                   s.record_error.empty() ? "" : "error: ", s.record_summary.c_str());
    }
    if (s.stopped_by_signal) return 128 + s.stopped_by_signal;
    return s.record_error.empty() ? 0 : 1;
  }
  const std::filesystem::path log =
      log_file.empty() ? std::filesystem::path(out_dir) / "log.csv" : std::filesystem::path(log_file);
  options.record_file = record_file;
  options.record_compression = record_compression;
  options.record_attachments = {cell_file};
  if (!scenario_file.empty()) options.record_attachments.push_back(scenario_file);
  if (cell.treatment.enabled) options.treatment_file = std::filesystem::path(log).replace_extension(".treatment");
  const auto summary = avt::app::RunCellSite(cell, options, site, log);
  return PrintRunSummary(summary, "");
}
#endif

#ifdef AVT_HAVE_DDS
// `avteleop security init|issue|check`
int Security(Args& args) {
  if (args.empty()) UsageError("security: init DIR, issue DIR SITE or check DIR SITE");
  const std::string sub = args.take();
  if (sub != "init" && sub != "issue" && sub != "check") UsageError("security: unknown subcommand '" + sub + "'");
  if (args.empty()) UsageError("security " + sub + " needs a folder");
  const std::filesystem::path dir = args.take();
  std::string site;
  if (sub != "init") {
    if (args.empty()) UsageError("security " + sub + " needs a site (cell, station, or a viewer's name)");
    site = args.take();
  }
  avt::link::CredentialOptions options;
  bool replace = false;
  std::string role = site == "cell" || site == "station" ? site : "viewer";
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--days" && sub != "check") options.days = static_cast<int>(TakeNumber(args, a, 1.0, 36500.0));
    else if (a == "--replace" && sub == "init") replace = true;
    else if (a == "--role" && sub == "issue") role = TakeValue(args, a);
    else UsageError("security " + sub + ": unknown option '" + a + "'");
  }
  if (sub == "check") {
    const auto files = avt::link::CredentialsIn(dir, site);
    avt::link::CheckCredentials(files, "");
    std::printf("[avteleop] security: %s: %s, issued by %s, its permissions and the governance signed by it: valid\n",
                site.c_str(), avt::link::CertificateSubject(files.certificate).c_str(),
                avt::link::CertificateSubject(files.ca).c_str());
    return 0;
  }
  if (sub == "init") {
    avt::link::InitCredentials(dir, options, replace);
    std::printf("[avteleop] security: a new CA and the cell's and the station's credentials in %s (valid %d days):\n"
                "  both sites:   %s/ca.pem, %s/governance.p7s\n"
                "  the cell:     %s/cell/ (identity.pem, identity.key, permissions.p7s)\n"
                "  the station:  %s/station/\n"
                "  keep %s/ca.key off the sites (it issues identities). Set [link] security = \"%s\".\n",
                dir.c_str(), options.days, dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
    return 0;
  }
  avt::link::SecurityRole r;
  if (role == "cell") r = avt::link::SecurityRole::kCell;
  else if (role == "station") r = avt::link::SecurityRole::kStation;
  else if (role == "viewer") r = avt::link::SecurityRole::kViewer;
  else UsageError("security issue: --role is cell, station or viewer, not '" + role + "'");
  avt::link::IssueCredentials(dir, site, r, options);
  std::printf("[avteleop] security: new credentials for '%s' (%s, valid %d days) in %s/%s/\n", site.c_str(), role.c_str(),
              options.days, dir.c_str(), site.c_str());
  return 0;
}
#endif

int ForwardKinematics(Args& args) {
  std::string cell_file = avt::config::DefaultCellConfigPath().string();
  std::vector<double> values;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--cell") {
      cell_file = TakeValue(args, a);
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(a.c_str(), &end);
    if (end == a.c_str() || *end != '\0') UsageError("fk: '" + a + "' is not a number");
    values.push_back(v);
  }
  const auto cell = avt::config::LoadCellConfig(cell_file);
  const auto chain = avt::kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link,
                                                          cell.robot.tip_link, cell.robot.joints);
  if (static_cast<int>(values.size()) != chain.num_joints()) {
    UsageError("fk: the chain has " + std::to_string(chain.num_joints()) + " joints, " +
               std::to_string(values.size()) + " values given");
  }
  avt::kinematics::JointVector q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) q[i] = values[static_cast<size_t>(i)];
  const auto p = avt::kinematics::PoseVector(chain.ForwardKinematics(q));
  std::printf("x %.6f y %.6f z %.6f roll %.6f pitch %.6f yaw %.6f\n", p[0], p[1], p[2], p[3], p[4],
              p[5]);
  if (!chain.WithinPositionLimits(q)) std::printf("[avteleop] warning: q is outside the joint limits\n");
  return 0;
}

int Plugins(Args& args) {
  if (!args.empty()) {
    const std::string sub = args.take();
    if (sub != "check") UsageError("plugins: unknown subcommand '" + sub + "'");
    if (args.empty()) UsageError("plugins check needs a plugin file");
    const std::string file = args.take();
    avt::plugin_host::ConformanceOptions options;
    std::unique_ptr<avt::config::Document> params;
    while (!args.empty()) {
      const std::string a = args.take();
      if (a != "--params") UsageError("plugins check: unknown option '" + a + "'");
      params = avt::config::Document::ParseFile(TakeValue(args, a));
      // [check]: what the check's host offers the plugin (not a parameter of it)
      if (const auto check = params->root().OptionalTable("check")) {
        if (check->Has("robot_q")) options.robot_q = check->RequireNumbers("robot_q");
        if (check->Has("workpiece")) options.workpiece_mesh = check->RequireExistingPath("workpiece").string();
        if (check->Has("urdf")) {  // the robot the host offers (avt.robot-model/1)
          options.robot_urdf = check->RequireExistingPath("urdf").string();
          options.robot_base_link = check->RequireString("base_link");
          options.robot_tip_link = check->RequireString("tip_link");
        }
        const auto xyz = check->GetVec3("workpiece_xyz", {0.0, 0.0, 0.0});
        for (int i = 0; i < 3; ++i) options.workpiece_pose.position[i] = xyz[static_cast<size_t>(i)];
        const double yaw = check->GetDouble("workpiece_yaw", 0.0);  // rad about z
        options.workpiece_pose.orientation[0] = std::cos(yaw / 2);
        options.workpiece_pose.orientation[3] = std::sin(yaw / 2);
        options.period_s = check->GetDouble("period", options.period_s);
        if (!(options.period_s >= 1e-4 && options.period_s <= 10.0)) check->Fail("period", "must be in [0.0001, 10] s");
        options.updates = static_cast<int>(check->GetInt("updates", options.updates));
        if (options.updates < 1 || options.updates > 100000) check->Fail("updates", "must be in [1, 100000]");
        options.paced = check->GetBool("paced", false);
        options.cycles = static_cast<int>(check->GetInt("cycles", options.cycles));
        if (options.cycles < 1 || options.cycles > 100) check->Fail("cycles", "must be in [1, 100]");
        params->RejectUnknownKeysIn("check");
      }
      options.params = params->AsOpaqueTable("check");
    }
    const auto report = avt::plugin_host::CheckPluginFile(file, options);
    std::printf("%s\n", file.c_str());
    for (const auto& line : report.lines) std::printf("  %s\n", line.c_str());
    std::printf("verdict: %s\n", report.passed ? "PASS" : "FAIL");
    return report.passed ? 0 : 1;
  }
  std::printf("search path:\n");
  for (const auto& dir : avt::plugin_host::PluginSearchPath()) std::printf("  %s\n", dir.c_str());
  const auto listings = avt::plugin_host::ListPlugins();
  std::printf("%zu plugin file(s)\n", listings.size());
  for (const auto& listing : listings) {
    if (!listing.error.empty()) {
      std::printf("%s\n  not loadable: %s\n", listing.file.c_str(), listing.error.c_str());
      continue;
    }
    std::printf("%s  (plugin ABI %s)\n", listing.file.c_str(),
                avt::plugin_host::VersionString(listing.abi_version).c_str());
    for (const auto& p : listing.plugins) {
      std::printf("  %-36s %-10s %s %s (%s)\n", p.id.c_str(), p.kind.c_str(), p.name.c_str(),
                  p.version.c_str(), p.vendor.c_str());
    }
  }
  return 0;
}

int Report(Args& args) {
  if (args.empty()) UsageError("report needs a log file");
  const std::string log = args.take();
  std::string out_dir = std::filesystem::path(log).parent_path().string();
  std::string treatment_map;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--out") out_dir = TakeValue(args, a);
    else if (a == "--treatment-map") treatment_map = TakeValue(args, a);
    else UsageError("report: unknown option '" + a + "'");
  }
  if (out_dir.empty()) out_dir = ".";
  std::string csv = log;
  if (std::filesystem::path(log).extension() == ".mcap") {  // a recording: its periods are the log's rows
    csv = (std::filesystem::path(out_dir) / (std::filesystem::path(log).stem().string() + ".csv")).string();
    std::string error, note;
    if (!avt::record::RecordingToCsv(log, csv, &error, &note)) throw avt::ConfigError(log, "", error);
    if (!note.empty()) std::fprintf(stderr, "[avteleop] warning: %s: %s\n", log.c_str(), note.c_str());
    std::printf("[avteleop] the log of %s rebuilt from its /avteleop/period messages: %s\n", log.c_str(), csv.c_str());
    // and its treatment map, from the same periods on the cell it was recorded on (when that is here)
    avt::record::Recording recording;
    if (treatment_map.empty() && avt::record::LoadRecording(log, &recording, &error) && !recording.cell_file.empty() &&
        std::filesystem::exists(recording.cell_file)) {
      const auto cell = avt::config::LoadCellConfig(recording.cell_file);
      if (cell.treatment.enabled) {
        avt::treatment::TreatmentMap map(avt::geometry::LoadMesh(cell.workpiece.mesh), avt::app::TreatmentParamsOf(cell));
        avt::app::RebuildTreatment(recording.periods, cell, &map);
        const auto file = std::filesystem::path(csv).replace_extension(".treatment");
        map.Save(file);
        std::printf("[avteleop] its treatment map rebuilt from the same periods: %s\n", file.c_str());
      }
    }
  }
  avt::app::ReportOptions options;
  options.treatment_map = treatment_map;
  const auto s = avt::app::WriteReport(csv, out_dir, options);
  std::printf("[avteleop] report of %s: closest approach %.2f mm, constraint active %.1f s\n", log.c_str(),
              s.min_distance_mm, s.constraint_active_s);
  if (s.has_treatment) {
    std::printf("[avteleop] treatment map %s: %s %.4f m2, %.1f %% treated, within the band %.1f %%, under %.1f %%, over "
                "%.1f %% (treatment.png, treatment_band.png)\n", s.treatment_map.string().c_str(),
                s.treatment_has_area ? "area to treat" : "whole workpiece", s.treatment_area_m2, 100.0 * s.treatment_treated,
                100.0 * s.treatment_within, 100.0 * s.treatment_under, 100.0 * s.treatment_over);
  }
  std::printf("[avteleop] outputs: %s/summary.json, report.md, distance.png, pose.png, trajectory.png, "
              "trajectory_side.png, accelerations.png, force.png, haptic.png (with an operator)\n", out_dir.c_str());
  return 0;
}

// `avteleop recover F.mcap [--out G.mcap]`: a recording cut short (SIGKILL, a power cut, a full
// disk) rewritten whole: every record up to the last valid one, with new indexes and a summary.
// Without --out the file is replaced and the original kept beside it as F.mcap.truncated.
int Recover(Args& args) {
  if (args.empty()) UsageError("recover needs a recording (F.mcap)");
  const std::filesystem::path in = args.take();
  std::filesystem::path out;
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--out") out = TakeValue(args, a);
    else UsageError("recover: unknown option '" + a + "'");
  }
  avt::mcap::McapContent content;
  std::string error;
  if (!avt::mcap::McapRead(in, &content, &error)) throw avt::ConfigError(in.string(), "", error);
  std::printf("[avteleop] %s: %s; %zu messages on %zu channels in %u chunks, %zu attachments, %llu of %llu bytes valid\n",
              in.c_str(), content.complete ? "complete" : ("cut short: " + content.stopped).c_str(),
              content.messages.size(), content.channels.size(), content.chunks, content.attachments.size(),
              static_cast<unsigned long long>(content.valid_bytes),
              static_cast<unsigned long long>(std::filesystem::file_size(in)));
  const bool in_place = out.empty();
  const std::filesystem::path target = in_place ? std::filesystem::path(in.string() + ".recovering") : out;
  if (!avt::mcap::McapWriteAll(content, target, &error)) throw avt::ConfigError(target.string(), "", error);
  if (in_place) {
    const std::filesystem::path kept = in.string() + ".truncated";
    std::filesystem::rename(in, kept);
    std::filesystem::rename(target, in);
    std::printf("[avteleop] rewrote %s whole (the original kept as %s)\n", in.c_str(), kept.c_str());
  } else {
    std::printf("[avteleop] wrote %s\n", out.c_str());
  }
  return 0;
}

int GenerateAssets(Args& args) {
  std::string out_dir = avt::config::DefaultCellConfigPath().parent_path().parent_path().string();
  while (!args.empty()) {
    const std::string a = args.take();
    if (a == "--out") out_dir = TakeValue(args, a);
    else UsageError("generate-assets: unknown option '" + a + "'");
  }
  for (const auto& file : avt::app::GenerateAssets(out_dir)) {
    std::printf("%s\n", (std::filesystem::path(out_dir) / file).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) args.items.emplace_back(argv[i]);
  // `avteleop --help`, `-h`, `--version` are commands; any other leading option is the main job's
  const bool word = !args.empty() && (args.items[0] == "--help" || args.items[0] == "-h" || args.items[0] == "--version");
  const bool main_job = args.empty();  // `avteleop` alone: a newcomer's first run
  const std::string command = args.empty() || (!word && args.items[0].rfind("-", 0) == 0) ? "run" : args.take();
  try {
    if (command == "run") {
      const int status = Run(args, false);
      if (main_job && status == 0) {  // what to look at next
        std::printf("[avteleop] next: `avteleop report avteleop-out/headless-demo/log.csv` draws the run (plots, "
                    "summary.json); `avteleop gui` shows the same cell live (or `avteleop snapshot --out cell.png` "
                    "without a display); the paper's experiments are scenarios: `avteleop run --scenario "
                    "assets/scenarios/experiment1_three_points.toml` (docs/SCENARIOS.md)\n");
      }
      return status;
    }
    if (command == "reach") return Run(args, true);
    if (command == "fk") return ForwardKinematics(args);
    if (command == "generate-assets") return GenerateAssets(args);
    if (command == "plugins") return Plugins(args);
    if (command == "report") return Report(args);
    if (command == "recover") return Recover(args);
    if (command == "snapshot") return Snapshot(args);
    if (command == "gui") return Gui(args, std::string());
    if (command == "replay") {
      if (args.empty() || args.items[args.next].rfind("--", 0) == 0) UsageError("replay needs a recording (F.mcap)");
      const std::string file = args.take();
      return Gui(args, std::string(), file);
    }
#ifdef AVT_HAVE_DDS
    if (command == "cell") return Site(args, false);
    if (command == "station") return Site(args, true);
    if (command == "security") return Security(args);
#else
    if (command == "cell" || command == "station" || command == "security") {
      std::fprintf(stderr, "[avteleop] %s: this build has no DDS link (Cyclone DDS: cyclonedds-dev, cyclonedds-tools)\n",
                   command.c_str());
      return 1;
    }
#endif
    if (command == "version" || command == "--version") {
      std::printf("avteleop %s\n", AVT_VERSION_STRING);
      return 0;
    }
    if (command == "help" || command == "--help" || command == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    UsageError("unknown command '" + command + "'");
  } catch (const avt::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[avteleop] error: %s\n", e.what());
    return 1;
  }
}
