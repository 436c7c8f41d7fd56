#include <atomic>
#include "avt/app/gui.h"

#include <epoxy/gl.h>
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <optional>
#include <thread>

#include "avt/app/cell_run.h"
#include "avt/cell/live_operator.h"
#include "avt/app/scene.h"
#include "avt/app/snapshot.h"
#include "avt/app/treatment_run.h"
#include "avt/app/treatment_view.h"
#include "avt/geometry/mesh.h"
#include "avt/app/xr.h"
#include "avt/base/latest.h"
#include "avt/config/cell_config.h"
#include "avt/render/renderer.h"
#include "avt/safety/supervisor.h"

namespace avt::app {

std::vector<InjectedKey> ParseInjection(const std::string& text) {
  std::vector<InjectedKey> out;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    if (item.empty()) continue;
    InjectedKey k;
    const auto a = item.find(':');
    if (a == std::string::npos) throw std::invalid_argument("--inject: '" + item + "' is not T:KEY[:up]");
    k.t = std::stod(item.substr(0, a));
    std::string key = item.substr(a + 1);
    const auto b = key.find(':');
    if (b != std::string::npos) {
      const std::string mode = key.substr(b + 1);
      if (mode != "up" && mode != "down") throw std::invalid_argument("--inject: '" + item + "': after the key, up or down");
      k.down = mode == "down";
      key = key.substr(0, b);
    }
    if (!KeyFromName(key, &k.key)) throw std::invalid_argument("--inject: unknown key '" + key + "'");
    out.push_back(k);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
  return out;
}

namespace {

// What the cell thread hands the GUI thread each control period: plain words (avt::Latest).
struct GuiFrame {
  double t, q[7], tool[3], stylus[3], d, phi_d, force, device_force[3], workpiece[7];
  uint64_t workpiece_version;
  char reason[96];  // a copy: the station's comes from the network
  int joints, indicator;
  bool has_stylus, holding, intrusion;
};

GuiFrame ToWire(const CellFrameState& s) {
  GuiFrame w{};
  w.t = s.t;
  for (size_t i = 0; i < 7; ++i) w.q[i] = s.q[i];
  for (int i = 0; i < 3; ++i) {
    w.tool[i] = s.tool[i];
    w.stylus[i] = s.stylus[i];
    w.device_force[i] = s.device_force[i];
  }
  w.d = s.d;
  w.phi_d = s.phi_d;
  w.force = s.force;
  for (size_t i = 0; i < 7; ++i) w.workpiece[i] = s.workpiece[i];
  w.workpiece_version = s.workpiece_version;
  const char* why = s.reason ? s.reason : "";
  size_t n = 0;
  for (; why[n] && n + 1 < sizeof w.reason; ++n) w.reason[n] = why[n];
  w.reason[n] = '\0';
  w.joints = s.joints;
  w.indicator = s.indicator;
  w.has_stylus = s.has_stylus;
  w.holding = s.holding;
  w.intrusion = s.intrusion;
  return w;
}

CellFrameState FromWire(const GuiFrame& w) {
  CellFrameState s;
  s.t = w.t;
  for (size_t i = 0; i < 7; ++i) s.q[i] = w.q[i];
  s.tool = Eigen::Vector3d(w.tool[0], w.tool[1], w.tool[2]);
  s.stylus = Eigen::Vector3d(w.stylus[0], w.stylus[1], w.stylus[2]);
  s.device_force = Eigen::Vector3d(w.device_force[0], w.device_force[1], w.device_force[2]);
  s.d = w.d;
  s.phi_d = w.phi_d;
  s.force = w.force;
  for (size_t i = 0; i < 7; ++i) s.workpiece[i] = w.workpiece[i];
  s.workpiece_version = w.workpiece_version;
  s.reason = w.reason;  // valid while `w` is
  s.joints = w.joints;
  s.indicator = w.indicator;
  s.has_stylus = w.has_stylus;
  s.holding = w.holding;
  s.intrusion = w.intrusion;
  return s;
}

struct History {
  static constexpr size_t kLength = 400;  // the last ~6-15 s (one sample per frame at the display rate)
  std::deque<float> d, phi_d, force, device;
  void Push(const CellFrameState& s) {
    auto push = [](std::deque<float>& q, double v) {
      q.push_back(static_cast<float>(v));
      if (q.size() > kLength) q.pop_front();
    };
    push(d, 1e3 * s.d);
    push(phi_d, 1e3 * s.phi_d);
    push(force, s.force);
    push(device, s.device_force.norm());
  }
};

void Plot(const char* label, const std::deque<float>& q, const char* unit) {
  std::vector<float> v(q.begin(), q.end());
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%s: %.2f %s", label, v.empty() ? 0.0f : v.back(), unit);
  ImGui::PlotLines("##plot", v.data(), static_cast<int>(v.size()), 0, overlay, FLT_MAX, FLT_MAX, ImVec2(300, 60));
}

}  // namespace

GuiResult RunGui(Platform& platform, const GuiOptions& o) {
  const auto cell = config::LoadCellConfig(o.cell.empty() ? config::DefaultCellConfigPath().parent_path() / "teleoperation.toml" : o.cell);
  LiveOperator live;
  Latest<GuiFrame> latest;  // the cell thread writes, the GUI thread reads: no lock on the cell's loop
  History history;
  uint64_t last_t_key = 0;

  // the cell on its own thread, on the wall clock
  CellRunOptions run;
  run.duration_s = o.duration > 0.0 ? o.duration + 1.0 : 3600.0;
  run.realtime = true;
  run.live = &live;
  run.record_file = o.record_file;
  run.record_compression = o.record_compression;
  std::string record_summary, record_error;  // the cell thread's, read after the join
  run.on_period = [&](const CellFrameState& s) { latest.Write(ToWire(s)); };
  // the treatment map: fed on the cell's journal thread, drawn here from the exchange's copy; a
  // replay's is rebuilt here from the recording's periods
  TreatmentShading shading;
  bool show_treatment = o.treatment_view != "off";
  if (show_treatment && !ParseShading(o.treatment_view, &shading)) {
    throw ConfigError("", "treatment", "'" + o.treatment_view + "': one of force_time, dwell, passes, band, off");
  }
  treatment::MapExchange map_exchange;
  std::optional<treatment::TreatmentMap> shown_map;  // the GUI thread's copy
  std::optional<treatment::TreatmentMap> replay_map;
  size_t replay_next = 0;  // the recording's periods added to replay_map so far
  const bool has_treatment = cell.treatment.enabled && !o.backend;
  const bool replay_treatment = cell.treatment.enabled && o.replay && o.replay->recording;
  std::string treatment_error;
  if (has_treatment) {
    run.treatment_out = &map_exchange;
    run.treatment_file = o.treatment_file;
    run.treatment_from = o.treatment_from;
  }
  if (replay_treatment) replay_map.emplace(geometry::LoadMesh(cell.workpiece.mesh), TreatmentParamsOf(cell));
  treatment::Coverage final_coverage;
  std::string treatment_saved;
  // a cell with a vision system ([vision], depth cameras): the cloud is what its cameras see, each
  // point coloured by its distance to the model, handed over from the vision thread
  CloudExchange camera_cloud;
  const bool has_vision = cell.vision.line > 0;
  if (has_vision) run.cloud_out = &camera_cloud;
  size_t camera_cloud_points = 0;
  int camera_clouds = 0;
  // the cell thread's error: written before `cell_failed` is set (release), read by the GUI thread
  // only after it sees the flag (acquire) or after the join
  std::string cell_error;
  std::atomic<bool> cell_failed{false};
  std::thread cell_thread([&] {
    try {
      if (o.backend) {  // the robot's site is elsewhere (avteleop gui --station)
        o.backend(&live, run.on_period, &camera_cloud);
      } else {
        const auto summary = RunCell(cell, run, o.log);
        record_summary = summary.record_summary;
        record_error = summary.record_error;
        final_coverage = summary.treatment;
        treatment_saved = summary.treatment_file.string();
        treatment_error = summary.treatment_error;
        if (!summary.log_error.empty()) throw std::runtime_error("the log stopped: " + summary.log_error);
      }
    } catch (const std::exception& e) {
      cell_error = e.what();
      cell_failed.store(true, std::memory_order_release);
    }
  });

  GuiResult result;
  result.platform = platform.Describe();
  const std::string gl = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  render::Renderer renderer(gl.find("llvmpipe") != std::string::npos || gl.find("softpipe") != std::string::npos);
  SetCloudDrawing(&renderer, o.cloud_path, o.cloud_stride);
  AvScene scene(cell, &renderer);
  // without cameras the cloud is sampled from the scene (docs/GUI.md)
  if (o.cloud_points > 0 && !has_vision) scene.SimulateCloud(scene.X_BW(), scene.X_BW(), o.cloud_points);
  ImGui_ImplOpenGL3_Init("#version 330");
  const std::vector<std::string> views = render::Camera::Names();
  size_t view = 0;
  render::Camera camera = render::Camera::Named(views[view], scene.WorkpieceCentre());
  double zoom = 1.0, speed = 1.0;
  int coloring = static_cast<int>(render::CloudColoring::kDistanceToModel);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  // the headset, when asked for and there
  std::unique_ptr<xr::Headset> headset;
  std::unique_ptr<XrPresenter> presenter;
  bool deadman_latched = false;  // the view was lost: the deadman counts again once let go
  if (o.xr) {
    xr::HeadsetOptions ho;
    ho.validation = o.xr_validation;
    ho.width = o.xr_eye_width;
    ho.height = o.xr_eye_height;
    std::string why;
    try {
      if (!platform.XrBinding(&ho.graphics, &why)) throw std::runtime_error(why);
      headset = std::make_unique<xr::Headset>(ho);
      presenter = std::make_unique<XrPresenter>(headset.get(), &renderer, scene.WorkpieceCentre());
      SetCloudDrawing(&renderer, o.cloud_path, o.cloud_stride);  // what the operator asked, over the headset's
      if (o.xr_fail_after_frames >= 0) headset->FailAfterFrames(o.xr_fail_after_frames);
      char text[256];
      std::snprintf(text, sizeof text, "the headset: %s on %s, %dx%d per eye, %s colour, %s", headset->system().c_str(),
                    headset->runtime().c_str(), headset->eye_width(), headset->eye_height(),
                    headset->srgb() ? "sRGB" : "RGBA8",
                    headset->submits_depth() ? "depth submitted" : "no depth layer");
      std::printf("[avteleop] --xr: %s%s\n", text, headset->validation_enabled() ? " (core validation layer on)" : "");
    } catch (const std::exception& e) {
      headset.reset();
      std::printf("[avteleop] --xr: %s: using the desktop window\n", e.what());
    }
    std::fflush(stdout);
  }
  auto close_headset = [&] {  // its figures kept in the result
    if (!headset) return;
    const auto& st = headset->stats();
    result.xr_frames += st.frames;
    result.xr_rendered += st.rendered;
    result.xr_missed += st.missed;
    result.xr_max_wait_ms = std::max(result.xr_max_wait_ms, st.max_wait_ms);
    result.xr_validation_errors += headset->messages().errors;
    presenter.reset();
    headset.reset();
  };
  auto drop_headset = [&](const std::string& why) {
    const bool engaged = live.deadman.load();
    close_headset();
    live.deadman.store(false);
    deadman_latched = true;
    std::printf("[avteleop] --xr: the headset stopped (%s): back to the desktop window%s\n", why.c_str(),
                engaged ? "; the robot stopped (a lost view releases the deadman)" : "");
    std::fflush(stdout);
  };
  InputState input;
  uint64_t shown_workpiece = 0;
  bool shading_changed = false;
  uint64_t replay_shown_version = 0;
  double replay_recoloured = -1.0;
  int shading_choice = show_treatment ? (shading.band ? 3 : static_cast<int>(shading.quantity)) : 4;
  size_t next_injection = 0;
  const double start = platform.Time();
  double last = start;
  bool shot_taken = false;

  while (!platform.ShouldClose()) {
    const double now = platform.Time() - start;
    // the end: but not before the last frame's screenshot is taken (a frame slower than the 50 ms
    // window below, on a loaded machine, ended the run without one: the CI's vision GUI test)
    if (o.duration > 0.0 && now >= o.duration && (o.screenshot.empty() || shot_taken || o.screenshot_at >= 0.0)) break;
    if (cell_failed.load(std::memory_order_acquire)) break;
    while (next_injection < o.inject.size() && o.inject[next_injection].t <= now) {
      platform.Inject(o.inject[next_injection].key, o.inject[next_injection].down);
      ++next_injection;
    }
    platform.BeginFrame(&input);
    const double dt = std::clamp(platform.Time() - start - (last - start), 0.0, 0.1);
    last = platform.Time();

    // the stand-in: keys (or the gamepad's stick and triggers) move the hand at 5 cm/s, scaled
    // down by the zoom as the stylus would be; the deadman on the space bar (or button A)
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.x() += (input.Down(Key::kForward) ? 1.0 : 0.0) - (input.Down(Key::kBack) ? 1.0 : 0.0) + input.stick_y;
    v.y() += (input.Down(Key::kLeft) ? 1.0 : 0.0) - (input.Down(Key::kRight) ? 1.0 : 0.0) - input.stick_x;
    v.z() += (input.Down(Key::kUp) ? 1.0 : 0.0) - (input.Down(Key::kDown) ? 1.0 : 0.0) + input.lift;
    ReplayControl* replay = o.replay;
    // play / pause; play at the end starts over
    auto toggle_play = [&] {
      if (replay->paused.load() && replay->position.load() >= replay->end) replay->seek.store(replay->start);
      replay->paused.store(!replay->paused.load());
    };
    if (replay) {  // the keys drive the timeline; nothing moves a robot
      v.setZero();
      if (input.Pressed(Key::kDeadman)) toggle_play();
      if (input.Pressed(Key::kLeft)) replay->seek.store(std::max(replay->start, replay->position.load() - 5.0));
      if (input.Pressed(Key::kRight)) replay->seek.store(std::min(replay->end, replay->position.load() + 5.0));
      if (input.Pressed(Key::kSpeed100)) replay->speed.store(1.0);
      if (input.Pressed(Key::kSpeed50)) replay->speed.store(0.5);
      if (input.Pressed(Key::kSpeed25)) replay->speed.store(0.25);
    }
    offset += (0.05 / zoom) * dt * v;
    if (input.Pressed(Key::kZoomIn)) zoom = std::min(8.0, zoom * 1.25);
    if (input.Pressed(Key::kZoomOut)) zoom = std::max(1.0, zoom / 1.25);
    zoom = std::clamp(zoom * std::pow(1.1, input.scroll), 1.0, 8.0);
    if (input.Pressed(Key::kSpeed100) && !o.replay) speed = 1.0;
    if (input.Pressed(Key::kSpeed50) && !o.replay) speed = 0.5;
    if (input.Pressed(Key::kSpeed25) && !o.replay) speed = 0.25;
    if (input.Pressed(Key::kViewNext)) {
      view = (view + 1) % views.size();
      camera = render::Camera::Named(views[view], scene.WorkpieceCentre());
    }
    if (input.Pressed(Key::kAbort) && !o.replay) live.abort.store(true);
    if (input.Pressed(Key::kReset) && !o.replay) live.reset.store(true);
    camera.yaw -= 0.005 * input.mouse_dx;
    camera.pitch = std::clamp(camera.pitch + 0.005 * input.mouse_dy, -0.2, 1.5);
    camera.zoom = zoom;
    live.dx.store(offset.x());
    live.dy.store(offset.y());
    live.dz.store(offset.z());
    // the deadman: the key (or button A); in the headset only while the operator sees the cell
    // (the session FOCUSED), and after a lost view only once let go and pressed again
    const bool deadman_input = !replay && (input.Down(Key::kDeadman) || input.gamepad_deadman);
    if (headset && !headset->focused() && deadman_input && !deadman_latched) {
      deadman_latched = true;
      std::printf("[avteleop] --xr: the headset's view is not the operator's (session %s): the deadman released\n",
                  xr::SessionStateName(headset->state()));
    }
    if (!deadman_input) deadman_latched = false;
    live.deadman.store(deadman_input && !deadman_latched);
    if (input.Pressed(Key::kRecenter) && presenter) presenter->Recenter();
    live.zoom.store(zoom);
    live.speed_factor.store(speed);

    CellFrameState state;
    GuiFrame wire;
    const bool ready = latest.Read(&wire);
    if (ready) {
      state = FromWire(wire);
      const uint64_t key = static_cast<uint64_t>(std::llround(state.t * 100.0));
      if (replay && replay->recording && key != last_t_key) {
        // a replay's plots: the recorded periods before the one shown (every 2nd: ~8 s), also after a seek
        const auto& periods = replay->recording->periods;
        const size_t k = replay->recording->PeriodAt(state.t);
        history = History{};
        for (size_t i = k >= 2 * History::kLength ? k - 2 * History::kLength + 2 : k % 2; i <= k; i += 2) {
          history.Push(FrameFromRecord(periods[i]));
        }
      } else if (key != last_t_key) {
        history.Push(state);  // one sample per new control period seen
      }
      last_t_key = key;
    } else {
      state.SetJoints(cell.robot.home);
    }
    const uint64_t period_count = latest.writes();
    if (camera_cloud.Take()) {
      renderer.SetCloud(camera_cloud.Read());
      camera_cloud_points = camera_cloud.Read().size();
      ++camera_clouds;
    }
    int width = 0, height = 0;
    platform.FramebufferSize(&width, &height);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (ready && state.workpiece_version != shown_workpiece) {  // vision registered the workpiece again
      shown_workpiece = state.workpiece_version;
      Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
      X_BW.translation() = Eigen::Vector3d(state.workpiece[0], state.workpiece[1], state.workpiece[2]);
      X_BW.linear() = Eigen::Quaterniond(state.workpiece[3], state.workpiece[4], state.workpiece[5], state.workpiece[6])
                          .normalized().toRotationMatrix();
      scene.SetWorkpiecePose(X_BW);
    }
    bool recolour = shading_changed;
    shading_changed = false;
    if (has_treatment && map_exchange.TakeIfNewer(&shown_map)) recolour = true;
    if (replay_map && ready) {  // the replay's map: the recording's periods up to the one shown
      const auto& periods = replay->recording->periods;
      const size_t k = replay->recording->PeriodAt(state.t) + 1;
      if (k < replay_next) {
        replay_map->Clear();
        replay_next = 0;
      }
      RebuildTreatment(periods, cell, &*replay_map, replay_next, k);
      replay_next = std::max(replay_next, std::min(k, periods.size()));
      const double wall = platform.Time();
      if (replay_map->version() != replay_shown_version && (wall - replay_recoloured >= 0.1 || replay->paused.load())) {
        replay_shown_version = replay_map->version();
        replay_recoloured = wall;
        recolour = true;
      }
    }
    const treatment::TreatmentMap* map = replay_map ? &*replay_map : shown_map ? &*shown_map : nullptr;
    if (map && recolour) scene.SetTreatment(*map, shading);
    scene.set_treatment_visible(show_treatment);
    render::Frame frame = scene.MakeFrame(state);
    frame.coloring = static_cast<render::CloudColoring>(coloring);
    if (frame.coloring == render::CloudColoring::kHeight) frame.range = {0.15f, 0.45f};
    if (frame.coloring == render::CloudColoring::kDepth) frame.range = {0.5f, 2.5f};
    bool mirrored = false;
    if (presenter) {
      try {
        presenter->SetZoom(zoom);
        render::Frame eyes = frame;
        eyes.legend = false;  // a 2-D overlay: the panel is the headset's 2-D
        const XrFrameResult f = presenter->Frame(eyes, StatusPanel(state, zoom, live.deadman.load()), width, height);
        mirrored = f.rendered;
        if (!headset->ended().empty()) drop_headset(headset->ended());
      } catch (const std::exception& e) {
        drop_headset(e.what());
      }
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, width, height);
    }
    if (!mirrored) renderer.Render(frame, camera, width, height);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    const auto state_enum = static_cast<safety::State>(state.indicator);
    const safety::Rgb c = safety::StateColor(state_enum);
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("avteleop", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextColored(ImVec4(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, 1.0f), "state: %s", safety::StateName(state_enum));
    if (state.reason && state.reason[0]) ImGui::Text("stopped: %s", state.reason);
    if (state.intrusion) ImGui::TextColored(ImVec4(0.9f, 0.1f, 0.1f, 1.0f), "INTRUSION: something unmodelled in the workspace");
    ImGui::Text("t %.2f s   d %.1f mm   phi_d %.1f mm   force %.1f N", state.t, 1e3 * state.d, 1e3 * state.phi_d, state.force);
    if (replay) {
      ImGui::Text("replay %s   zoom [+/-] %.2f", replay->file.c_str(), zoom);
      if (!replay->note.empty()) ImGui::TextColored(ImVec4(0.9f, 0.6f, 0.1f, 1.0f), "%s", replay->note.c_str());
    } else {
      ImGui::Text("deadman [space] %s   zoom [+/-] %.2f   speed [1/2/3] %.0f %%", live.deadman.load() ? "held" : "open",
                  zoom, 100.0 * speed);
      if (!o.record_file.empty()) ImGui::TextDisabled("recording to %s", o.record_file.string().c_str());
      if (!o.link_note.empty()) {
        ImGui::TextColored(o.link_secured ? ImVec4(0.2f, 0.75f, 0.3f, 1.0f) : ImVec4(0.9f, 0.1f, 0.1f, 1.0f), "%s",
                           o.link_note.c_str());
      }
    }
    ImGui::Separator();
    ImGui::Text(replay ? "devices (rates; as recorded, none runs)" : "devices (rates)");
    const double elapsed = std::max(1e-3, platform.Time() - start);
    for (const auto& p : cell.plugins) {
      ImGui::BulletText("%s  %s  %.0f Hz", p.name.c_str(), p.plugin_id.c_str(), 1.0 / p.period_s);
    }
    if (replay) {
      ImGui::BulletText("recorded periods shown: %.0f /s", static_cast<double>(period_count) / elapsed);
    } else if (o.backend) {
      ImGui::BulletText("cell statuses over the link: %.0f /s", static_cast<double>(period_count) / elapsed);
    } else {
      ImGui::BulletText("control periods logged: %.0f /s (100 nominal)", static_cast<double>(period_count) / elapsed);
    }
    ImGui::BulletText("render: %.0f FPS (cloud: %s, stride %d)", result.frames / elapsed,
                      render::CloudPathName(renderer.cloud_path()), renderer.cloud_stride());
    if (has_vision) ImGui::BulletText("cameras' cloud: %zu points (%d clouds)", camera_cloud_points, camera_clouds);
    ImGui::Separator();
    Plot("d", history.d, "mm");
    Plot("phi_d", history.phi_d, "mm");
    Plot("pressing force", history.force, "N");
    Plot("stylus force", history.device, "N");
    ImGui::Separator();
    const char* colorings[] = {"depth", "height", "distance to the model"};
    ImGui::Combo("cloud colour", &coloring, colorings, 3);
    if (map) {  // the treatment map: what to show, and the coverage of the area to treat
      const char* views_of_map[] = {"force x time", "dwell", "passes", "target band", "off"};
      if (ImGui::Combo("treatment map", &shading_choice, views_of_map, 5)) {
        show_treatment = shading_choice != 4;
        shading.band = shading_choice == 3;
        if (shading_choice < 3) shading.quantity = static_cast<treatment::Quantity>(shading_choice);
        shading_changed = true;
      }
      const treatment::Coverage& cov = scene.treatment_coverage();  // computed when it was last coloured
      const auto& mp = map->params();
      ImGui::Text("%s %.3f m2: treated %.1f %%", map->has_area() ? "area to treat" : "whole workpiece", cov.area_m2,
                  100.0 * cov.treated);
      ImGui::Text("%s %.1f-%.1f %s: within %.1f %%  under %.1f %%  over %.1f %%", treatment::QuantityLabel(mp.band_quantity),
                  mp.target * (1.0 - mp.band), mp.target * (1.0 + mp.band), treatment::QuantityUnit(mp.band_quantity),
                  100.0 * cov.within, 100.0 * cov.under, 100.0 * cov.over);
      result.has_treatment = true;
      result.treatment = cov;
    }
    if (replay) {  // the timeline
      float at = static_cast<float>(replay->position.load());
      if (ImGui::SliderFloat("##timeline", &at, static_cast<float>(replay->start), static_cast<float>(replay->end),
                             "%.2f s")) {
        replay->seek.store(at);
      }
      ImGui::SameLine();
      ImGui::Text("of %.1f s", replay->end);
      if (ImGui::Button(replay->paused.load() ? "play [space]" : "pause [space]", ImVec2(120, 30))) toggle_play();
      ImGui::SameLine();
      const float speeds[] = {0.25f, 0.5f, 1.0f, 2.0f, 4.0f, 8.0f};
      const char* speed_names[] = {"0.25x", "0.5x", "1x", "2x", "4x", "8x"};
      int chosen = 2;
      for (int k = 0; k < 6; ++k) {
        if (std::abs(replay->speed.load() - speeds[k]) < 1e-6) chosen = k;
      }
      ImGui::SetNextItemWidth(80);
      if (ImGui::Combo("speed", &chosen, speed_names, 6)) replay->speed.store(speeds[chosen]);
      ImGui::TextDisabled("keys: space play/pause, a/d seek 5 s, 1/2/3 speed, v view, right-drag orbit, wheel zoom");
    } else {
      float speed_f = static_cast<float>(speed);
      if (ImGui::SliderFloat("velocity reduction", &speed_f, 0.1f, 1.0f)) speed = speed_f;
      ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.75f, 0.08f, 0.08f, 1.0f));
      if (ImGui::Button("ABORT [esc]", ImVec2(150, 40))) live.abort.store(true);
      ImGui::PopStyleColor();
      ImGui::SameLine();
      if (ImGui::Button("reset [backspace]", ImVec2(150, 40))) live.reset.store(true);
      if (has_vision) {
        ImGui::SameLine();
        if (ImGui::Button("re-register", ImVec2(110, 40))) live.reregister.store(true);
      }
      ImGui::TextDisabled("keys: w/s a/d r/f move, v view, right-drag orbit, wheel zoom");
    }
    ImGui::End();
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    ++result.frames;
    const double t_now = platform.Time() - start;
    const bool shoot_now = !o.screenshot.empty() && !shot_taken && o.screenshot_at >= 0.0 && t_now >= o.screenshot_at;
    if (shoot_now) {
      render::WritePng(render::ReadFramebuffer(width, height), o.screenshot);
      shot_taken = true;
    }
    result.last_state = safety::StateName(state_enum);
    result.simulated_s = state.t;
    // the last frame's screenshot: read before the swap
    const bool last_frame = o.duration > 0.0 && platform.Time() - start + 0.05 >= o.duration;  // or past it
    if (!o.screenshot.empty() && !shot_taken && o.screenshot_at < 0.0 && last_frame) {
      render::WritePng(render::ReadFramebuffer(width, height), o.screenshot);
      shot_taken = true;
    }
    platform.EndFrame();
  }
  if (headset) {  // the end of the run: the session ended as the spec says (to EXITING), then closed
    try {
      headset->ExitSession(100);
    } catch (const std::exception& e) {
      std::printf("[avteleop] --xr: ending the session: %s\n", e.what());
    }
    close_headset();
  }
  live.stop.store(true);
  cell_thread.join();
  result.camera_clouds = camera_clouds;
  result.record_summary = record_summary;
  result.record_error = record_error;
  if (has_treatment) {  // the cell's own figures at its end (the last frame may be 0.1 s older)
    result.has_treatment = true;
    result.treatment = final_coverage;
    result.treatment_file = treatment_saved;
    result.treatment_error = treatment_error;
  }
  result.treatment_drawn = scene.treatment_drawn();
  ImGui_ImplOpenGL3_Shutdown();
  result.seconds = platform.Time() - start;
  if (cell_failed.load(std::memory_order_acquire)) throw std::runtime_error(cell_error);
  return result;
}

}  // namespace avt::app
