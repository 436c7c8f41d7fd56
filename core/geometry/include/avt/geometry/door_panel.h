// The car-door outer panel of the paper's experiments (Section 5), as a parametric surface.
//
// The paper gives no drawing of its door, so this one is chosen to exercise what the controller
// must handle on a real door: a gentle double curvature and a sharp concave style line.
// In the panel frame D: x along the door's length (u), y along its height (v), z the outward
// normal side. The surface is the height field
//
//   z(u, v) = -u^2 / (2 R_u) - v^2 / (2 R_v) + crease(v)
//
// where crease(v) adds a slope `s` above the style line v = v_c. The slope ramps linearly over a
// band of width w = r_fillet * turn, which is a fillet of radius ~r_fillet in which the normal turns
// by `turn`: concave seen from +z (a valley), the case that makes the nearest point jump sides.
#pragma once

#include <Eigen/Core>

#include "avt/geometry/mesh.h"

namespace avt::geometry {

struct DoorPanelParams {
  double length = 0.90;            // m, along x (u in [-length/2, length/2])
  double height = 0.60;            // m, along y (v in [-height/2, height/2])
  double radius_u = 4.0;           // m, convex curvature radius along the length
  double radius_v = 1.5;           // m, convex curvature radius across
  double crease_v = 0.08;          // m, where the style line runs (v_c)
  double crease_turn_deg = 17.0;   // deg, how far the normal turns across the style line
  double crease_radius = 0.020;    // m, fillet radius of the style line
  double spacing_u = 0.010;        // m, grid step along the length
  double spacing_v = 0.005;        // m, grid step across, away from the style line
  double spacing_crease = 0.0005;  // m, grid step across within +-crease_band of the style line
  double crease_band = 0.010;      // m
};

class DoorPanel {
 public:
  explicit DoorPanel(const DoorPanelParams& params = {});

  const DoorPanelParams& params() const { return params_; }
  // The extra slope above the style line, chosen so that the normal turns by crease_turn_deg.
  double crease_slope() const { return slope_; }
  // Width of the fillet band in v.
  double crease_width() const { return width_; }

  double Height(double u, double v) const;
  Eigen::Vector2d Gradient(double u, double v) const;  // dz/du, dz/dv
  Eigen::Vector3d Normal(double u, double v) const;    // unit, outward (+z side)

  // The triangulated surface with analytic vertex normals. Deterministic.
  Mesh MakeMesh() const;

 private:
  double CreaseHeight(double v) const;
  double CreaseSlope(double v) const;

  DoorPanelParams params_;
  double slope_ = 0.0;
  double width_ = 0.0;
};

// A table in its frame: the top surface at z = 0, centred on the origin, legs below.
Mesh MakeTable(double length = 1.2, double width = 0.8, double height = 0.75);

}  // namespace avt::geometry
