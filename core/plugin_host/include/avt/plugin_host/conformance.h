// `avteleop plugins check FILE`: loads one plugin file and checks it against the ABI's contract.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avt/config/document.h"

namespace avt::plugin_host {

struct ConformanceOptions {
  int cycles = 3;          // create/init/activate/update/deactivate/destroy cycles per plugin
  int updates = 200;       // updates per cycle
  double period_s = 0.01;  // the period activate() is given and update() is timed against
  config::OpaqueTable params;  // the instance parameters (empty: every plugin must init on defaults)
};

struct ConformanceReport {
  bool passed = false;
  std::vector<std::string> lines;  // one finding per line, "ok: ..." or "FAIL: ..."
};

// Checks: the file loads; its ABI version is compatible; entry, factory and descriptors are
// complete; each plugin creates, initialises with default parameters, provides its kind's
// extension with no null function, activates, updates within its period without errors (a robot:
// then reports a finite state of its joint count and accepts it back as a command), deactivates
// and is destroyed, `cycles` times; the file unloads and loads again.
ConformanceReport CheckPluginFile(const std::filesystem::path& file, const ConformanceOptions& options = {});

}  // namespace avt::plugin_host
