// The treatment map as a picture: the report's top view of the workpiece (a PNG, no GL needed)
// and the colours both it and the AV scene use — the cloud's colormap over [0, range], or the
// target band's three colours (under: the colormap's low end, within: its middle, over: its top).
#pragma once

#include <array>
#include <string>

#include "avt/render/image.h"
#include "avt/treatment/treatment_map.h"

namespace avt::app {

struct TreatmentShading {
  treatment::Quantity quantity = treatment::Quantity::kForceTime;
  bool band = false;       // the target band's three colours instead of the value
  double range = 0.0;      // the colormap's top; <= 0: DefaultRange
};

// The band's quantity: twice the target (the target is the colormap's middle, green); the others:
// the largest value on the map (at least a small positive number).
double DefaultRange(const treatment::TreatmentMap& map, treatment::Quantity quantity);

// An element's colour (RGB 0..1), or false when it is drawn as the bare workpiece (untreated and,
// in band mode, outside the area to treat).
bool ElementColor(const treatment::TreatmentMap& map, size_t e, const TreatmentShading& shading, double range,
                  std::array<float, 3>* rgb);

// The top view: looking down the workpiece frame's z axis (the door's outward normal), the
// workpiece in light grey, the treated elements coloured, a legend and the coverage underneath.
// Deterministic (a golden-image test holds it).
render::Image RenderTreatmentTopView(const treatment::TreatmentMap& map, const TreatmentShading& shading,
                                     int width = 960);

// "force x time (N s)", "passes", "force x time: target band 4.0-6.0 N s"
std::string ShadingLabel(const treatment::TreatmentMap& map, const TreatmentShading& shading);

}  // namespace avt::app
