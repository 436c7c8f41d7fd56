// Shared by the fuzz targets: the input as a file (the readers take paths, as the product does),
// one per process, in the build's temporary folder.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace avt::fuzz {

inline std::filesystem::path WriteInput(const uint8_t* data, size_t size, const std::string& extension) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("avt-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto file = dir / ("input" + extension);
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return file;
}

}  // namespace avt::fuzz
