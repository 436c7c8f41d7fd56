// `avteleop snapshot`: the AV scene of a scenario at simulated time T, rendered offscreen through
// EGL (no display, no X server) into a PNG.
#pragma once

#include <filesystem>
#include <string>

#include "avt/render/colormap.h"

namespace avt::app {

struct SnapshotOptions {
  std::filesystem::path scenario;  // empty: the cell alone, at its home pose
  std::filesystem::path cell;      // used when there is no scenario (empty: the default cell)
  double time = 0.0;               // s of simulated time
  int width = 1280, height = 720;
  std::string view = "operator";   // render::Camera::Names()
  double zoom = 1.0;
  render::CloudColoring coloring = render::CloudColoring::kDistanceToModel;
  size_t cloud_points = 200000;    // 0: no cloud
  std::string cloud_path;          // "", points, splat: SetCloudDrawing
  int cloud_stride = 0;            // 0: the renderer's own
  bool legend = true;
  // The treatment map of the run up to `time` on the workpiece (docs/TREATMENT.md): "" none, or
  // force_time, dwell, passes, band (the target band's three colours)
  std::string treatment;
  // The headset's two eyes instead of a desktop camera (docs/XR.md): a session on the OpenXR
  // runtime (XR_RUNTIME_JSON selects one) through EGL with no display, run until it renders a
  // frame; the eye images written as submitted, the left to `png`, the right to `right_png`.
  // width x height is then per eye (0 x 0: the runtime's recommended size).
  bool xr = false;
  std::filesystem::path right_png;
  bool xr_validation = false;  // the Khronos core validation layer
};

struct SnapshotResult {
  std::string renderer;  // GL_RENDERER
  double time = 0.0;     // the simulated time of the frame drawn
  int indicator = 0;     // safety::State shown
  std::string xr_runtime, xr_system;  // with xr: the runtime and headset that rendered
  int eye_width = 0, eye_height = 0, xr_frames = 0, xr_errors = 0;
  size_t treatment_drawn = 0;  // the map's elements drawn (with `treatment`)
  size_t cloud_points = 0;     // the cloud's points (drawn as the cloud path draws them)
  bool camera_cloud = false;   // the cameras' (a vision cell's), not one sampled from the scene
};

// "force_time" / "dwell" / "passes" / "band" as a shading; false for anything else.
bool ParseShading(const std::string& name, struct TreatmentShading* shading);

// Throws ConfigError / std::runtime_error naming the file or the rendering step that failed.
SnapshotResult Snapshot(const SnapshotOptions& options, const std::filesystem::path& png);

}  // namespace avt::app
