// libFuzzer target: a treatment map file from anywhere (`avteleop report`, `run --treatment-from`
// take the operator's files). The reader must never crash, hang or read out of bounds; what it
// accepts it writes back, and that file reads back with the same values (a property: a violation
// aborts, a finding).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "avt/base/error.h"
#include "avt/treatment/treatment_map.h"
#include "fuzz_input.h"

namespace {

void Check(const std::filesystem::path& file) {
  try {
    const auto map = avt::treatment::TreatmentMap::LoadFile(file);
    const auto again = file.parent_path() / "again.treatment";
    map.Save(again);
    const auto back = avt::treatment::TreatmentMap::LoadFile(again);
    if (back.size() != map.size() || back.fingerprint() != map.fingerprint()) std::abort();
    for (size_t e = 0; e < map.size(); ++e) {
      if (back.dwell(e) != map.dwell(e) || back.force_time(e) != map.force_time(e) || back.passes(e) != map.passes(e) ||
          back.in_area(e) != map.in_area(e)) {
        std::abort();
      }
    }
    (void)map.ComputeCoverage();
  } catch (const avt::ConfigError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Check(avt::fuzz::WriteInput(data, size, ".treatment"));
  // the same bytes with their checksum made right: the checks behind it see the mutations too
  if (size >= 8) {
    std::vector<uint8_t> fixed(data, data + size);
    const uint64_t sum = avt::treatment::MapChecksum(fixed.data(), size - 8);
    std::memcpy(fixed.data() + size - 8, &sum, 8);
    Check(avt::fuzz::WriteInput(fixed.data(), size, ".fixed.treatment"));
  }
  return 0;
}
