#include "avt/app/gui.h"

#include <epoxy/gl.h>
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avt/app/cell_run.h"
#include "avt/app/live_operator.h"
#include "avt/app/scene.h"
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

struct History {
  static constexpr size_t kLength = 600;  // 6 s of control periods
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
  std::mutex mutex;
  CellFrameState latest;
  bool have_state = false;
  History history;
  uint64_t periods = 0;

  // the cell on its own thread, on the wall clock
  CellRunOptions run;
  run.duration_s = o.duration > 0.0 ? o.duration + 1.0 : 3600.0;
  run.realtime = true;
  run.live = &live;
  run.on_period = [&](const CellFrameState& s) {
    std::lock_guard<std::mutex> lock(mutex);  // the GUI's copy; the cell's own loop takes no lock
    latest = s;
    have_state = true;
    history.Push(s);
    ++periods;
  };
  std::string cell_error;
  std::thread cell_thread([&] {
    try {
      RunCell(cell, run, o.log);
    } catch (const std::exception& e) {
      cell_error = e.what();
    }
  });

  GuiResult result;
  result.platform = platform.Describe();
  const std::string gl = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  render::Renderer renderer(gl.find("llvmpipe") != std::string::npos || gl.find("softpipe") != std::string::npos);
  AvScene scene(cell, &renderer);
  if (o.cloud_points > 0) scene.SimulateCloud(scene.X_BW(), scene.X_BW(), o.cloud_points);
  ImGui_ImplOpenGL3_Init("#version 330");
  const std::vector<std::string> views = render::Camera::Names();
  size_t view = 0;
  render::Camera camera = render::Camera::Named(views[view], scene.WorkpieceCentre());
  double zoom = 1.0, speed = 1.0;
  int coloring = static_cast<int>(render::CloudColoring::kDistanceToModel);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  InputState input;
  size_t next_injection = 0;
  const double start = platform.Time();
  double last = start;
  bool shot_taken = false;
  bool aborted_by_button = false;

  while (!platform.ShouldClose()) {
    const double now = platform.Time() - start;
    if (o.duration > 0.0 && now >= o.duration) break;
    if (!cell_error.empty()) break;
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
    offset += (0.05 / zoom) * dt * v;
    if (input.Pressed(Key::kZoomIn)) zoom = std::min(8.0, zoom * 1.25);
    if (input.Pressed(Key::kZoomOut)) zoom = std::max(1.0, zoom / 1.25);
    zoom = std::clamp(zoom * std::pow(1.1, input.scroll), 1.0, 8.0);
    if (input.Pressed(Key::kSpeed100)) speed = 1.0;
    if (input.Pressed(Key::kSpeed50)) speed = 0.5;
    if (input.Pressed(Key::kSpeed25)) speed = 0.25;
    if (input.Pressed(Key::kViewNext)) {
      view = (view + 1) % views.size();
      camera = render::Camera::Named(views[view], scene.WorkpieceCentre());
    }
    if (input.Pressed(Key::kAbort)) live.abort.store(true);
    if (input.Pressed(Key::kReset)) live.reset.store(true);
    camera.yaw -= 0.005 * input.mouse_dx;
    camera.pitch = std::clamp(camera.pitch + 0.005 * input.mouse_dy, -0.2, 1.5);
    camera.zoom = zoom;
    live.dx.store(offset.x());
    live.dy.store(offset.y());
    live.dz.store(offset.z());
    live.deadman.store(input.Down(Key::kDeadman) || input.gamepad_deadman);
    live.zoom.store(zoom);
    live.speed_factor.store(speed);

    CellFrameState state;
    uint64_t period_count;
    bool ready;
    {
      std::lock_guard<std::mutex> lock(mutex);
      state = latest;
      ready = have_state;
      period_count = periods;
    }
    if (!ready) state.q = cell.robot.home;
    int width = 0, height = 0;
    platform.FramebufferSize(&width, &height);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    render::Frame frame = scene.MakeFrame(state);
    frame.coloring = static_cast<render::CloudColoring>(coloring);
    if (frame.coloring == render::CloudColoring::kHeight) frame.range = {0.15f, 0.45f};
    if (frame.coloring == render::CloudColoring::kDepth) frame.range = {0.5f, 2.5f};
    renderer.Render(frame, camera, width, height);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    const auto state_enum = static_cast<safety::State>(state.indicator);
    const safety::Rgb c = safety::StateColor(state_enum);
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
    ImGui::Begin("avteleop", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextColored(ImVec4(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, 1.0f), "state: %s", safety::StateName(state_enum));
    if (state.reason && state.reason[0]) ImGui::Text("stopped: %s", state.reason);
    ImGui::Text("t %.2f s   d %.1f mm   phi_d %.1f mm   force %.1f N", state.t, 1e3 * state.d, 1e3 * state.phi_d, state.force);
    ImGui::Text("deadman [space] %s   zoom [+/-] %.2f   speed [1/2/3] %.0f %%", live.deadman.load() ? "held" : "open",
                zoom, 100.0 * speed);
    ImGui::Separator();
    ImGui::Text("devices (rates)");
    const double elapsed = std::max(1e-3, platform.Time() - start);
    for (const auto& p : cell.plugins) {
      ImGui::BulletText("%s  %s  %.0f Hz", p.name.c_str(), p.plugin_id.c_str(), 1.0 / p.period_s);
    }
    ImGui::BulletText("control periods logged: %.0f /s (100 nominal)", static_cast<double>(period_count) / elapsed);
    ImGui::BulletText("render: %.0f FPS (%d cloud stride)", result.frames / elapsed, renderer.cloud_stride());
    ImGui::Separator();
    {
      std::lock_guard<std::mutex> lock(mutex);
      Plot("d", history.d, "mm");
      Plot("phi_d", history.phi_d, "mm");
      Plot("pressing force", history.force, "N");
      Plot("stylus force", history.device, "N");
    }
    ImGui::Separator();
    const char* colorings[] = {"depth", "height", "distance to the model"};
    ImGui::Combo("cloud colour", &coloring, colorings, 3);
    float speed_f = static_cast<float>(speed);
    if (ImGui::SliderFloat("velocity reduction", &speed_f, 0.1f, 1.0f)) speed = speed_f;
    ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.75f, 0.08f, 0.08f, 1.0f));
    if (ImGui::Button("ABORT [esc]", ImVec2(150, 40))) {
      live.abort.store(true);
      aborted_by_button = true;
    }
    ImGui::PopStyleColor();
    ImGui::SameLine();
    if (ImGui::Button("reset [backspace]", ImVec2(150, 40))) live.reset.store(true);
    ImGui::TextDisabled("keys: w/s a/d r/f move, v view, right-drag orbit, wheel zoom");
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
    const bool last_frame = o.duration > 0.0 && platform.Time() - start + 0.05 >= o.duration;
    if (!o.screenshot.empty() && !shot_taken && o.screenshot_at < 0.0 && last_frame) {
      render::WritePng(render::ReadFramebuffer(width, height), o.screenshot);
      shot_taken = true;
    }
    platform.EndFrame();
  }
  live.stop.store(true);
  cell_thread.join();
  ImGui_ImplOpenGL3_Shutdown();
  result.seconds = platform.Time() - start;
  (void)aborted_by_button;
  if (!cell_error.empty()) throw std::runtime_error(cell_error);
  return result;
}

}  // namespace avt::app
