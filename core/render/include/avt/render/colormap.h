// The cloud's colormap (five stops: dark blue, cyan, green, yellow, red), the same as
// shaders/colormap.glsl. t in [0, 1].
#pragma once

#include <array>

namespace avt::render {

std::array<float, 3> Colormap(float t);

enum class CloudColoring : int { kDepth = 0, kHeight = 1, kDistanceToModel = 2 };
const char* CloudColoringName(CloudColoring coloring);  // "depth", "height", "distance"

}  // namespace avt::render
