// The generator of the meshes stored under assets/: robot links, tool, car door, table.
//
// Everything it writes is deterministic (same bytes every run), so the test suite regenerates the
// assets into a temporary folder and compares them with the stored ones.
#pragma once

#include <filesystem>
#include <vector>

namespace avt::app {

// Writes every generated mesh below `assets_dir` (creating folders) and returns the files written,
// relative to `assets_dir`.
std::vector<std::filesystem::path> GenerateAssets(const std::filesystem::path& assets_dir);

}  // namespace avt::app
