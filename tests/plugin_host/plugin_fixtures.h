// Test plugin files and a log that tests can read.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avt/plugin_host/instance_host.h"
#include "test_support.h"

namespace avt::test {

inline std::filesystem::path TestPlugin(const std::string& variant) {
  return std::filesystem::path(AVT_TEST_PLUGIN_DIR) / ("test_plugin_" + variant + ".so");
}

inline std::filesystem::path TemplatePlugin() {
  return std::filesystem::path(AVT_PRODUCT_PLUGIN_DIR) / "avt_template_robot.so";
}

struct CapturedLog {
  std::vector<std::string> lines;
  plugin_host::LogSink sink() {
    return [this](avt_log_severity_t severity, const std::string& source, const std::string& message) {
      lines.push_back(std::to_string(severity) + " " + source + ": " + message);
    };
  }
  bool Contains(const std::string& part) const {
    for (const auto& line : lines) {
      if (line.find(part) != std::string::npos) return true;
    }
    return false;
  }
  std::string All() const {
    std::string all;
    for (const auto& line : lines) all += line + "\n";
    return all;
  }
};

}  // namespace avt::test
