// Helpers shared by the tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "avt/alloc_counter.h"

namespace avt::test {

// The seed for any random generator in a test (AVT_TEST_SEED, default 1).
unsigned Seed();

inline std::filesystem::path SourceDir() { return AVT_SOURCE_DIR; }
inline std::filesystem::path TestDataDir() { return AVT_TEST_DATA_DIR; }
inline std::filesystem::path BinaryDir() { return AVT_BINARY_DIR; }

// The product's plugin files, as the build makes them.
inline std::filesystem::path TemplatePluginFile() { return BinaryDir() / "lib/avteleop/plugins/avt_template_robot.so"; }
inline std::filesystem::path ControllerPluginFile() {
  return BinaryDir() / "lib/avteleop/plugins/avt_controller_task_priority.so";
}

// The cells of one CSV line, an empty last cell included ("a,b," is three cells).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
    cells.push_back(line.substr(start, comma - start));
  }
  cells.push_back(line.substr(start));
  return cells;
}

// A fresh empty folder under the build tree for one test.
std::filesystem::path ScratchDir(const std::string& name);

}  // namespace avt::test
