// The desktop GUI: the AV scene in a window with Dear ImGui panels (the state, device status and
// rates, live plots of d, phi_d and the forces, the parameters, an abort button), the simulated
// cell running on its own thread on the wall clock, and the keyboard / mouse / gamepad standing in
// for the stylus (docs/GUI.md has the keys). Platform-free: it talks to a Platform.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/app/replay.h"
#include "avt/app/platform.h"

namespace avt::app {

struct InjectedKey {
  double t = 0.0;  // s after the start
  Key key = Key::kDeadman;
  bool down = true;
};

struct GuiOptions {
  std::filesystem::path cell;       // empty: assets/cells/teleoperation.toml
  double duration = 0.0;            // s; 0: until the window closes
  std::vector<InjectedKey> inject;  // scripted key presses (tests, demos)
  std::filesystem::path screenshot; // written at the end (or at screenshot_at)
  double screenshot_at = -1.0;      // s; < 0: at the end
  size_t cloud_points = 200000;
  std::string cloud_path;           // "", points, splat: SetCloudDrawing (the headset keeps its own)
  int cloud_stride = 0;             // 0: the renderer's own
  std::filesystem::path log;        // the run's log (empty: none)
  // Runs the cell side instead of RunCell on the GUI's cell thread: the station of a two-program
  // run (`avteleop gui --station`: RunStation, the robot's site over DDS). It drives the stylus
  // from `live` until live->stop, and hands the GUI a frame per new cell status.
  // `cloud`: where the cameras' cloud from the cell goes (the GUI shows it).
  // The headset (docs/XR.md): an OpenXR session sharing the window's context (GLX); the window
  // then mirrors the left eye. No runtime, or one that fails: the desktop window, one line saying
  // why, and the robot stopped if the operator was engaged (a lost view is a released deadman).
  bool xr = false;
  bool xr_validation = false;   // the Khronos core validation layer
  int xr_fail_after_frames = -1;  // tests: the runtime "fails" after this many frames (xr::Headset::FailAfterFrames)
  int xr_eye_width = 0, xr_eye_height = 0;  // 0: the runtime's recommended size
  std::function<void(LiveOperator* live, const std::function<void(const CellFrameState&)>& on_period,
                     CloudExchange* cloud)>
      backend;
  // A recording played back (`avteleop replay`, set with a backend that plays it): the panel shows
  // its timeline instead of the operator's controls; space pauses, a / d seek 5 s, 1 / 2 / 3 set
  // the speed to 1, 0.5, 0.25.
  ReplayControl* replay = nullptr;
  // The station's link, said in the panel (green when secured, red when not): "" for none
  std::string link_note;
  bool link_secured = false;
  // non-empty: the session recorded as MCAP (the GUI's default: avteleop-out/sessions/, `--no-record`
  // turns it off), the cell's file attached
  std::filesystem::path record_file;
  std::string record_compression = "zstd";
  // The treatment map (docs/TREATMENT.md) on the workpiece: `treatment_view` force_time, dwell,
  // passes, band, or off (not drawn; the panel can turn it on); saved to `treatment_file` (the
  // GUI's default: beside the session's recording) every 30 s and at the end; `treatment_from`
  // continues a saved one. A replay rebuilds it from the recording's periods up to the moment shown.
  std::string treatment_view = "force_time";
  std::filesystem::path treatment_file, treatment_from;
};

struct GuiResult {
  int frames = 0;
  double seconds = 0.0;
  double simulated_s = 0.0;
  std::string last_state;  // the supervisor's state at the end
  std::string platform;
  int camera_clouds = 0;   // clouds from the cell's cameras shown (a cell with [vision])
  // the headset
  int xr_frames = 0, xr_rendered = 0, xr_missed = 0, xr_validation_errors = 0;
  double xr_max_wait_ms = 0.0;
  std::string record_summary, record_error;  // the session's recording (empty: none)
  // the treatment map at the end (as last drawn)
  bool has_treatment = false;
  treatment::Coverage treatment;
  size_t treatment_drawn = 0;        // elements drawn in the last frame's map
  std::string treatment_file, treatment_error;  // where it was saved; why not
};

// Parses "T:KEY[:up]" items separated by commas, e.g. "0.5:space,2:plus,3:space:up".
std::vector<InjectedKey> ParseInjection(const std::string& text);

GuiResult RunGui(Platform& platform, const GuiOptions& options);

}  // namespace avt::app
