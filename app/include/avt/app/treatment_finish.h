// The automatic mode takes the treatment map to finish what is under-treated (issue 22's optional
// part; docs/TREATMENT.md): a raster over the area to treat, rows 0.6-1 pad radius apart along the
// area's long direction, only the rows that cross under-treated elements, each row as long as its
// under-treated span, joined end to end (boustrophedon), its points put 1 mm inside the surface
// as the shipped automatic path's are; the speed chosen so that the rows' overlapping chords give
// the target force x time on average. It becomes the controller's `automatic_path` for one run that
// continues the saved map.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/config/cell_config.h"
#include "avt/geometry/mesh.h"
#include "avt/treatment/treatment_map.h"

namespace avt::app {

struct FinishPlan {
  std::vector<Eigen::Vector3d> path_B;  // m, B
  double speed = 0.0;                   // m/s along the rows
  double spacing = 0.0;                 // m between rows
  int rows = 0;                         // rows with under-treated elements
  double length_m = 0.0;                // of the path
  double duration_s = 0.0;              // the plan's estimate (rest-to-rest segments, the transfer)
  double under_m2 = 0.0;                // what it sets out to finish
  double force_n = 0.0;                 // the pressing force the speed is chosen for
};

// `force_n`: the pressing force the controller keeps in contact, when the map cannot say (its
// treated elements' force x time over dwell is used where it has some); rows `spacing_factor` pad
// radii apart (<= 0: as close as `max_speed` allows, 0.6 to 1 radius); the speed at most `max_speed`.
// Throws avt::ConfigError (field "treatment.area") when the map has no area to treat, or nothing
// in it is under-treated.
FinishPlan PlanFinish(const treatment::TreatmentMap& map, const geometry::Mesh& workpiece_W,
                      const Eigen::Isometry3d& X_BW, double force_n = 4.7, double max_speed = 0.05,
                      double spacing_factor = 0.0);

// The cell with its controller's automatic path replaced by the plan's (speed, no dwell at the
// points). Throws avt::ConfigError when no controller instance has an automatic_path.
config::CellConfig WithFinishPath(const config::CellConfig& cell, const FinishPlan& plan);

}  // namespace avt::app
