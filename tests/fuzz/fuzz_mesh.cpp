// libFuzzer target: the mesh loader's front end (the input guard, assimp, our checks). The first
// byte picks the format by extension, as a file's name would.
#include <cstdint>

#include "avt/base/error.h"
#include "avt/geometry/mesh.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExtensions[] = {".obj", ".stl", ".ply", ".dae"};
  const auto file = avt::fuzz::WriteInput(data + 1, size - 1, kExtensions[data[0] % 4]);
  try {
    (void)avt::geometry::LoadMesh(file);
  } catch (const avt::ConfigError&) {
  }
  return 0;
}
