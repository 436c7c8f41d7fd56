// The doctest main of every test binary. Tests are deterministic: anything random takes its seed
// from AVT_TEST_SEED (default 1) so that a failure reproduces.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdlib>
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

}  // namespace avt::test

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  return context.run();
}
