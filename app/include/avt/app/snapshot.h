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
  bool legend = true;
};

struct SnapshotResult {
  std::string renderer;  // GL_RENDERER
  double time = 0.0;     // the simulated time of the frame drawn
  int indicator = 0;     // safety::State shown
};

// Throws ConfigError / std::runtime_error naming the file or the rendering step that failed.
SnapshotResult Snapshot(const SnapshotOptions& options, const std::filesystem::path& png);

}  // namespace avt::app
