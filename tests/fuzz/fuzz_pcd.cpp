// libFuzzer target: the PCD reader (our header check, then PCL's reader).
#include <cstdint>
#include <stdexcept>

#include "avt/base/error.h"
#include "avt/pcd/pcd_io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = avt::fuzz::WriteInput(data, size, ".pcd");
  try {
    (void)avt::pcd::ReadCloud(file);
  } catch (const avt::ConfigError&) {
  }
  try {
    (void)avt::pcd::ReadDepthFrame(file);
  } catch (const avt::ConfigError&) {
  }
  return 0;
}
