// The two sites as two programs: the wiring of RunCell for the robot's site over the DDS link, and
// the operator's site's own loop.
#include "avt/app/sites.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "avt/cell/fault_injector.h"
#include "avt/cell/journal.h"
#include "avt/cell/operator_site.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/base/version.h"
#include "avt/record/session_recorder.h"
#include "avt/link/dds_link.h"
#include "avt/plugin_host/cell_runtime.h"
#include "placement.h"

namespace avt::app {

namespace {

using Clock = std::chrono::steady_clock;

std::string Where(const link::DdsLinkOptions& l) {
  return "domain " + std::to_string(l.domain) + ", interface " + l.interface + (l.security ? ", secured" : ", NOT secured");
}

// Waits for the other site's writer; false when a stop signal came. Throws std::runtime_error
// saying what to start (`program`) when `wait_s` passed without it.
bool WaitForPeer(const link::DdsLink& link, const SiteRunOptions& site, const char* who, const char* program,
                 const std::string& where) {
  const auto t0 = Clock::now();
  double next_note = 0.0;
  while (!link.peer_present()) {
    const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
    if (site.stop_signal && *site.stop_signal) return false;
    if (waited >= site.wait_s) {
      char why[320];
      std::snprintf(why, sizeof why,
                    "no %s appeared within %.0f s (%s): start `%s` with the same cell file, or check [link] and the "
                    "firewall (docs/DEPLOYMENT.md)",
                    who, site.wait_s, where.c_str(), program);
      throw std::runtime_error(why);
    }
    if (waited >= next_note) {
      std::printf("[avteleop] waiting for the %s (%s, %s)%s\n", who, program, where.c_str(), next_note == 0.0 ? "" : " ...");
      std::fflush(stdout);
      next_note += 5.0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

link::DdsLinkOptions SiteLinkOptions(const config::CellConfig& cell, const LinkOverrides& o, link::Role role) {
  link::DdsLinkOptions l;
  l.domain = o.domain >= 0 ? o.domain : cell.link.domain;
  l.interface = o.interface.empty() ? cell.link.interface : o.interface;
  l.peers = o.peers.empty() ? cell.link.peers : o.peers;
  l.deadline_s = cell.link.timeout;
  l.source = cell.source.string();
  l.cloud_bits_per_s = (o.cloud_mbps >= 0.0 ? o.cloud_mbps : cell.link.cloud_mbps) * 1e6;
  const bool off = o.security.empty() ? cell.link.security_off : o.security == "off";
  const std::filesystem::path dir =
      o.security.empty() || o.security == "off" ? cell.link.security : std::filesystem::path(o.security);
  if (!off && !dir.empty()) {
    l.security = link::CredentialsIn(dir, role == link::Role::kCell ? "cell" : "station");
  } else if (!off && l.interface != "lo") {
    throw ConfigError(l.source, "link.security",
                      "the link on interface '" + l.interface + "' leaves this machine and is not secured: anyone who "
                      "reaches that network could command the robot. Make credentials (`avteleop security init DIR`) "
                      "and set [link] security = \"DIR\" (or --security DIR), or say security = \"off\" (--security "
                      "off) to run it open (docs/DEPLOYMENT.md)", cell.link.line);
  }
  return l;
}

std::string PlainLinkWarning(const link::DdsLinkOptions& l) {
  if (l.security) return {};
  return "[avteleop] !!! WARNING: THE LINK IS NOT SECURED (interface " + l.interface + ", domain " +
         std::to_string(l.domain) + ") !!!\n"
         "[avteleop] !!! any program that reaches this network can publish the operator's command and move the robot,\n"
         "[avteleop] !!! and reads every joint and force in clear. A one-machine demo only: for two machines run\n"
         "[avteleop] !!! `avteleop security init DIR` and set [link] security = \"DIR\" (docs/DEPLOYMENT.md).\n";
}

CellRunSummary RunCellSite(const config::CellConfig& cell, CellRunOptions options, const SiteRunOptions& site,
                           const std::filesystem::path& log_file) {
  const link::DdsLinkOptions lo = SiteLinkOptions(cell, site.link, link::Role::kCell);
  std::fputs(PlainLinkWarning(lo).c_str(), stderr);
  auto joint_names = [&] {
    const auto chain = kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link,
                                                        cell.robot.joints);
    std::vector<std::string> names;
    for (int i = 0; i < chain.num_joints(); ++i) names.push_back(chain.joint(i).name);
    return names;
  };
  link::DdsLinkOptions with_names = lo;
  with_names.joint_names = joint_names();
  link::DdsLink dds(link::Role::kCell, with_names);
  std::printf("[avteleop] cell: the robot's site on DDS (%s); topics rt/avteleop/*; participant %s\n", Where(lo).c_str(),
              dds.guid_prefix().c_str());
  options.remote = &dds;
  options.realtime = true;
  options.link_timeout_s = cell.link.timeout;
  options.operator_script = nullptr;  // the operator is at the station
  options.live = nullptr;
  options.wait_for_operator = [&] {
    if (!WaitForPeer(dds, site, "operator station", "avteleop station", Where(lo))) {
      throw std::runtime_error("stopped while waiting for the operator station");
    }
    std::printf("[avteleop] cell: the operator station is there; the robot moves when the operator engages\n");
    std::fflush(stdout);
  };
  options.duration_s = site.duration_s;
  options.stop_signal = site.stop_signal;
  // the cameras' checked cloud (vision's thread hands it over) to the station, paced, on a thread
  // of its own: never the control loop's
  CloudExchange cloud;
  std::atomic<bool> cloud_quit{false};
  std::thread cloud_thread;
  uint64_t clouds_sent = 0, points_sent = 0, camera_points = 0;
  if (cell.vision.line > 0 && lo.cloud_bits_per_s > 0.0) {
    options.cloud_out = &cloud;
    double rate = 1e9;  // the registration cameras' rate: the fastest depth camera's period
    const plugin_host::PluginRegistry registry;
    for (const auto& pc : cell.plugins) {
      if (plugin_host::PluginKind(registry, pc.plugin_id) == AVT_PLUGIN_KIND_DEPTH) {
        rate = std::min(rate, 1.0 / pc.period_s);
      }
    }
    cloud_thread = std::thread([&, rate] {
      std::vector<float> xyzd;
      double clouds_rate = rate;  // the clouds' own rate, measured (vision may check fewer sets)
      auto last = Clock::now();
      bool first = true;
      while (!cloud_quit.load()) {
        if (!cloud.Take()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          continue;
        }
        const auto now = Clock::now();
        const double interval = std::chrono::duration<double>(now - last).count();
        if (!first && interval > 1e-3) clouds_rate = 0.7 * clouds_rate + 0.3 * std::min(rate, 1.0 / interval);
        first = false;
        last = now;
        const auto& points = cloud.Read();
        xyzd.resize(points.size() * 4);
        for (size_t i = 0; i < points.size(); ++i) {
          xyzd[4 * i] = points[i].x;
          xyzd[4 * i + 1] = points[i].y;
          xyzd[4 * i + 2] = points[i].z;
          xyzd[4 * i + 3] = points[i].distance;
        }
        points_sent += dds.PublishCloud(xyzd.data(), points.size(), clouds_rate);
        camera_points += points.size();
        ++clouds_sent;
      }
    });
  }
  CellRunSummary summary;
  try {
    summary = RunCell(cell, options, log_file);
  } catch (...) {
    cloud_quit.store(true);
    if (cloud_thread.joinable()) cloud_thread.join();
    throw;
  }
  cloud_quit.store(true);
  if (cloud_thread.joinable()) cloud_thread.join();
  if (clouds_sent > 0) {
    std::printf("[avteleop] cell: %llu clouds to the station, %.0f points each on average (of %.0f from the cameras; "
                "within %.1f Mbit/s)\n",
                static_cast<unsigned long long>(clouds_sent), static_cast<double>(points_sent) / clouds_sent,
                static_cast<double>(camera_points) / clouds_sent, lo.cloud_bits_per_s * 1e-6);
  }
  const link::DdsLinkStats s = dds.stats();
  const link::DelayFigures delay = dds.delays();
  std::printf("[avteleop] cell: commands' delay (station's wall clock to here): p50 %.2f ms, p99 %.2f ms, max %.2f ms "
              "over %zu\n", delay.p50_s * 1e3, delay.p99_s * 1e3, delay.max_s * 1e3, delay.samples);
  std::printf("[avteleop] cell: link: %llu statuses sent, %llu commands taken, %llu rejected (%s), %llu out of order, "
              "%llu DDS deadlines missed, %llu station session(s), %llu participant(s) refused by DDS Security\n",
              static_cast<unsigned long long>(s.sent), static_cast<unsigned long long>(s.received),
              static_cast<unsigned long long>(s.rejected), dds.last_rejection() ? dds.last_rejection() : "none",
              static_cast<unsigned long long>(s.out_of_order), static_cast<unsigned long long>(s.deadlines_missed),
              static_cast<unsigned long long>(s.peer_sessions), static_cast<unsigned long long>(s.refused));
  return summary;
}

StationRunSummary RunStation(const config::CellConfig& cell, const config::OperatorScript* script,
                             const SiteRunOptions& site, LiveOperator* live,
                             const std::function<void(const CellFrameState&)>& on_period, CloudExchange* cloud_out) {
  StationRunSummary summary;
  const link::DdsLinkOptions lo = SiteLinkOptions(cell, site.link, link::Role::kStation);
  std::fputs(PlainLinkWarning(lo).c_str(), stderr);
  const plugin_host::PluginRegistry registry;
  plugin_host::CellRuntime runtime(cell, registry, plugin_host::StderrLogSink, nullptr, plugin_host::Site::kOperator,
                                   /*paced=*/true);
  cell::Journal journal;  // the loop's messages, printed by the journal's writer thread
  double now = 0.0;
  journal.SetClock(&now);
  runtime.SetRtLog(&cell::Journal::RtLog, &journal);
  cell::FaultInjector faults(nullptr);
  std::unique_ptr<geometry::MeshDistance> wall;
  if (cell.teleop.wall) {  // the virtual workpiece, posed from the cell's status
    wall = std::make_unique<geometry::MeshDistance>(geometry::LoadMesh(cell.workpiece.mesh));
    wall->SetPose(ToIsometry(cell.workpiece.X_BO));
  }
  if (live && !runtime.has_haptic()) {
    throw ConfigError(cell.source.string(), "plugins", "the desktop stand-in drives a haptic device: the cell has none "
                                                       "(assets/cells/teleoperation.toml has the simulated stylus)");
  }
  link::DdsLink dds(link::Role::kStation, lo);
  cell::OperatorSite op(cell.teleop, &runtime, live ? nullptr : script, live, std::move(wall), &dds, &faults);
  std::printf("[avteleop] station: the operator's site on DDS (%s; participant %s), %s\n", Where(lo).c_str(),
              dds.guid_prefix().c_str(),
              runtime.has_haptic() ? "the cell's haptic device at the stylus" : "an ideal stylus (no haptic device)");
  if (!WaitForPeer(dds, site, "robot cell", "avteleop cell", Where(lo))) {  // a stop signal
    summary.stopped_by_signal = static_cast<int>(*site.stop_signal);
    return summary;
  }
  std::printf("[avteleop] station: the robot cell is there\n");
  std::fflush(stdout);

  // the station's recording: each cell status as taken here, the operator's side beside it
  std::optional<kinematics::Chain> chain;
  record::SessionRecorder session;
  if (!site.record_file.empty()) {
    chain.emplace(kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link, cell.robot.joints));
    record::SessionInfo info;
    for (int i = 0; i < chain->num_joints(); ++i) info.joint_names.push_back(chain->joint(i).name);
    info.base_frame = cell.robot.base_link;
    info.tool_frame = cell.robot.tip_link;
    info.attachments = site.record_attachments;
    if (info.attachments.empty() && !cell.source.empty()) info.attachments.push_back(cell.source);
    info.start_epoch_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    info.has_wrench = false;  // the station has the cell's compensated force (in the period), not the sensor
    info.metadata = {{"avteleop", AVT_VERSION_STRING}, {"cell", cell.name}, {"cell_file", cell.source.string()},
                     {"site", "station"}};
    AddRecordingScene(cell, *chain, &info);
    info.options.compression = site.record_compression == "none" ? "" : site.record_compression;
    std::string error;
    if (!session.Open(site.record_file, info, &error)) throw ConfigError(site.record_file.string(), "", error);
    journal.AddSink(&session);
  }

  // the cameras' cloud from the cell, gathered by the link, to the GUI (or only counted)
  std::atomic<bool> cloud_quit{false};
  uint64_t cloud_points = 0;
  std::thread cloud_thread([&] {
    std::vector<float> xyzd;
    while (!cloud_quit.load()) {
      if (!dds.TakeCloud(&xyzd)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      cloud_points += xyzd.size() / 4;
      if (!cloud_out) continue;
      auto& out = cloud_out->WriteBuffer();
      out.resize(xyzd.size() / 4);
      for (size_t i = 0; i < out.size(); ++i) out[i] = {xyzd[4 * i], xyzd[4 * i + 1], xyzd[4 * i + 2], xyzd[4 * i + 3]};
      cloud_out->Publish();
    }
  });
  struct JoinCloud {
    std::atomic<bool>& quit;
    std::thread& thread;
    ~JoinCloud() {
      quit.store(true);
      if (thread.joinable()) thread.join();
    }
  } join_cloud{cloud_quit, cloud_thread};

  const double dt = runtime.base_period_s();
  runtime.Activate();
  journal.Start();
  const auto pace_start = Clock::now();
  const auto ticks = static_cast<uint64_t>(std::llround(site.duration_s / dt));
  cell::PeriodRecord scratch;  // the operator's columns of a period (the station keeps no log yet)
  uint64_t last_session = 0, last_sequence = 0;
  double last_status_t = 0.0, silence_from = -1.0;
  for (uint64_t k = 0; k < ticks; ++k) {
    std::this_thread::sleep_until(pace_start + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(runtime.time_s())));
    if (site.stop_signal && *site.stop_signal) {
      summary.stopped_by_signal = static_cast<int>(*site.stop_signal);
      break;
    }
    if (live && live->stop.load()) break;
    runtime.BeginStep();
    const double t = now = runtime.time_s();
    // a restarted cell: its state starts over; anchor again on it
    const uint64_t cell_session = dds.peer_session();
    if (cell_session != last_session) {
      if (last_session != 0) {
        ++summary.cell_restarts;
        op.Resync();
        journal.Message(t, AVT_LOG_WARNING, "station", "the robot cell restarted: ", "anchoring again on its state");
      }
      last_session = cell_session;
    }
    op.Step(t);
    runtime.EndStep();
    op.FillRecord(&scratch);
    // the cell's silence (its status is the station's only news of it)
    if (op.feedback().sequence != last_sequence) {
      last_sequence = op.feedback().sequence;
      if (on_period) {  // what the cell looks like, from its status
        const cell::CellFeedback& f = op.feedback();
        CellFrameState frame;
        frame.t = t;
        frame.joints = std::min<int>(f.joints, static_cast<int>(frame.q.size()));
        for (int i = 0; i < frame.joints; ++i) frame.q[static_cast<size_t>(i)] = f.q[static_cast<size_t>(i)];
        frame.tool = f.tool.p;
        frame.indicator = static_cast<int>(f.state);
        frame.has_stylus = op.anchored();
        frame.stylus = op.command().stylus;
        frame.d = f.d;
        frame.force = f.force.norm();
        frame.device_force = op.haptic_output().force;
        frame.reason = f.reason;  // valid until the next status: the GUI copies the frame at once
        on_period(frame);
      }
      if (chain) {  // the status as a period of the station's recording (no allocation)
        if (cell::PeriodRecord* r = journal.ClaimRecord()) {
          const cell::CellFeedback& f = op.feedback();
          *r = scratch;  // the operator's columns: the device force, Eq. (10)'s, the wall
          r->t = t;
          r->joints = std::min<int>(f.joints, chain->num_joints());
          kinematics::JointVector q(chain->num_joints());
          q.setZero();
          for (int i = 0; i < r->joints; ++i) q[i] = r->q[static_cast<size_t>(i)] = f.q[static_cast<size_t>(i)];
          const auto pose = kinematics::PoseVector(chain->ForwardKinematics(q));
          for (int i = 0; i < 6; ++i) r->pose[static_cast<size_t>(i)] = pose[i];
          r->d = f.d;
          r->indicator = f.state;
          cell::SetRecordState(r, "station:", f.reason[0] ? f.reason : (f.feedback ? "driving" : "not driving"));
          r->has_force = true;
          for (int i = 0; i < 3; ++i) r->force[static_cast<size_t>(i)] = f.force[i];
          r->force_normal = f.force.norm();
          r->has_stylus = op.anchored();
          for (int i = 0; i < 3; ++i) {
            r->stylus[static_cast<size_t>(i)] = op.command().stylus[i];
            r->p_ref[static_cast<size_t>(i)] = op.command().stylus[i];
          }
          r->deadman = op.command().deadman;
          journal.CommitRecord();
        }
      }
      last_status_t = t;
      if (silence_from >= 0.0) {
        journal.Message(t, AVT_LOG_INFO, "station", "the robot cell is heard again", nullptr);
        summary.longest_silence_s = std::max(summary.longest_silence_s, t - silence_from);
        silence_from = -1.0;
      }
    } else if (last_sequence != 0 && silence_from < 0.0 && t - last_status_t > cell.link.timeout) {
      silence_from = last_status_t;
      ++summary.silences;
      journal.Message(t, AVT_LOG_WARNING, "station", "the robot cell is silent: ",
                      "no status for longer than [link] timeout (the robot stops on its side)");
    }
  }
  if (silence_from >= 0.0) summary.longest_silence_s = std::max(summary.longest_silence_s, now - silence_from);
  runtime.Deactivate();
  journal.Finish();
  if (chain) {
    session.Close();
    summary.record_summary = session.Summary();
    if (session.failed()) summary.record_error = session.error();
  }
  summary.wall_s = std::chrono::duration<double>(Clock::now() - pace_start).count();
  const link::DdsLinkStats s = dds.stats();
  summary.commands_sent = s.sent;
  summary.statuses_received = s.received;
  summary.statuses_rejected = s.rejected;
  summary.max_haptic_n = op.stats().max_haptic_n;
  summary.status_delay = dds.delays();
  cloud_quit.store(true);
  if (cloud_thread.joinable()) cloud_thread.join();
  summary.clouds = dds.clouds_received();
  summary.cloud_points = cloud_points;
  summary.cloud_chunks_lost = dds.cloud_chunks_lost();
  return summary;
}

}  // namespace avt::app
