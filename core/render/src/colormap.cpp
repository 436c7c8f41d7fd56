#include "avt/render/colormap.h"

#include <algorithm>

namespace avt::render {

std::array<float, 3> Colormap(float t) {
  static constexpr float c[5][3] = {
      {0.10f, 0.15f, 0.65f}, {0.00f, 0.75f, 0.90f}, {0.20f, 0.80f, 0.25f}, {0.98f, 0.85f, 0.10f}, {0.85f, 0.10f, 0.10f}};
  const float s = std::clamp(t, 0.0f, 1.0f) * 4.0f;
  const int i = std::min(3, static_cast<int>(s));
  const float f = s - static_cast<float>(i);
  return {c[i][0] + f * (c[i + 1][0] - c[i][0]), c[i][1] + f * (c[i + 1][1] - c[i][1]),
          c[i][2] + f * (c[i + 1][2] - c[i][2])};
}

const char* CloudColoringName(CloudColoring coloring) {
  switch (coloring) {
    case CloudColoring::kDepth: return "depth";
    case CloudColoring::kHeight: return "height";
    case CloudColoring::kDistanceToModel: return "distance";
  }
  return "unknown";
}

}  // namespace avt::render
