// The doctest main of every test binary. Tests are deterministic: anything random takes its seed
// from AVT_TEST_SEED (default 1) so that a failure reproduces.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <filesystem>

#include "test_support.h"

namespace avt::test {
unsigned Seed() {
  const char* env = std::getenv("AVT_TEST_SEED");
  return env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 1u;
}

std::filesystem::path ScratchDir(const std::string& name) {
  const auto dir = BinaryDir() / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A binary whose tests need something the machine may lack (an OpenXR runtime) defines its own:
// a non-empty reason skips the whole binary (exit 77, CTest's SKIP_RETURN_CODE) saying why.
__attribute__((weak)) std::string SkipReason() { return {}; }

}  // namespace avt::test

int main(int argc, char** argv) {
  const std::string skip = avt::test::SkipReason();
  if (!skip.empty()) {
    std::printf("SKIPPED: %s\n", skip.c_str());
    return 77;
  }
  doctest::Context context(argc, argv);
  return context.run();
}
