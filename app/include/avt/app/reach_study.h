// The headless demo of the embedded default cell: can the robot put its tool perpendicular on
// every part of the workpiece?
//
// The workpiece surface is sampled on a voxel grid; for each sample the tool is placed on the
// surface with its z-axis along -n (Section 4.1) by inverse kinematics within the joint limits,
// and the result (reachable or not, residuals, distance to the joint limits, manipulability) is
// written as a CSV and summarised as JSON. This is the check an integrator runs before placing a
// fixture; the closed-loop teleoperated run replaces it as the default job when the simulated
// cell lands.
#pragma once

#include <filesystem>
#include <string>

#include "avt/config/cell_config.h"

namespace avt::app {

struct ReachStudyOptions {
  double grid_step = 0.04;  // m, voxel size of the surface sampling
  double standoff = 0.0;    // m, tool above the surface along n
};

struct ReachStudySummary {
  int samples = 0;
  int reachable = 0;
  double min_manipulability = 0.0;      // over reachable samples, sqrt(det(J J^T))
  double min_limit_margin_deg = 0.0;    // over reachable samples
  double max_position_error_mm = 0.0;   // over reachable samples
  std::filesystem::path csv;
  std::filesystem::path json;
};

ReachStudySummary RunReachStudy(const config::CellConfig& cell, const ReachStudyOptions& options,
                                const std::filesystem::path& out_dir);

}  // namespace avt::app
