// libFuzzer target: the cell-config and scenario readers (TOML through toml++, then our schema).
// Expected outcomes: a config, or avt::ConfigError. Anything else (a crash, a sanitizer report, an
// other exception, a hang) is a finding.
#include <cstdint>
#include <string_view>

#include "avt/base/error.h"
#include "avt/config/cell_config.h"
#include "avt/config/document.h"
#include "avt/config/scenario_config.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    auto doc = avt::config::Document::ParseString(text, "fuzz.toml", "/nonexistent");
    doc->RejectUnknownKeys();
  } catch (const avt::ConfigError&) {
  }
  const auto file = avt::fuzz::WriteInput(data, size, ".toml");
  try {
    (void)avt::config::LoadCellConfig(file);
  } catch (const avt::ConfigError&) {
  }
  try {
    (void)avt::config::LoadScenarioConfig(file);
  } catch (const avt::ConfigError&) {
  }
  return 0;
}
