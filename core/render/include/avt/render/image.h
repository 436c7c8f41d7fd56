// RGBA8 images: what a render reads back, PNG in and out, and the comparison of golden-image
// tests (Magnum-style: a per-pixel maximum and a mean, both stated, and a diff image).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace avt::render {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // rows top to bottom
  const uint8_t* At(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
};

// Throws std::runtime_error naming the file.
void WritePng(const Image& image, const std::filesystem::path& file);
Image ReadPng(const std::filesystem::path& file);

struct ImageDifference {
  bool same_size = false;
  int max = 0;              // the largest channel difference, 0..255
  double mean = 0.0;        // mean channel difference over all pixels and channels (RGB)
  int pixels_over = 0;      // pixels with a channel difference above the per-pixel tolerance
};

// Compares RGB (alpha ignored); pixels_over counts differences above `pixel_tolerance`.
ImageDifference Compare(const Image& actual, const Image& expected, int pixel_tolerance);
// |actual - expected| per channel, amplified x4, alpha opaque.
Image Difference(const Image& actual, const Image& expected);

}  // namespace avt::render
