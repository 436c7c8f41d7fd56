// A pinhole camera: image size, focal lengths and principal point in pixels (OpenCV's convention:
// pixel (u, v) = (fx x/z + cx, fy y/z + cy) in the optical frame, z forward, x right, y down), and
// the depth range it measures. Shared by the depth renderer and the vision models.
#pragma once

namespace avt::geometry {

struct PinholeCamera {
  int width = 640, height = 480;                           // px
  double fx = 594.2, fy = 591.0, cx = 339.5, cy = 242.7;   // px
  double min_depth = 0.4, max_depth = 4.0;                 // m
};

}  // namespace avt::geometry
