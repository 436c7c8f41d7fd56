#include "avt/render/image.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace avt::render {

void WritePng(const Image& image, const std::filesystem::path& file) {
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  if (!stbi_write_png(file.c_str(), image.width, image.height, 4, image.rgba.data(), image.width * 4)) {
    throw std::runtime_error(file.string() + ": cannot write the PNG");
  }
}

Image ReadPng(const std::filesystem::path& file) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(file.c_str(), &w, &h, &n, 4);
  if (!data) throw std::runtime_error(file.string() + ": cannot read the PNG (" + stbi_failure_reason() + ")");
  Image image;
  image.width = w;
  image.height = h;
  image.rgba.assign(data, data + static_cast<size_t>(w) * h * 4);
  stbi_image_free(data);
  return image;
}

ImageDifference Compare(const Image& a, const Image& b, int pixel_tolerance) {
  ImageDifference d;
  d.same_size = a.width == b.width && a.height == b.height;
  if (!d.same_size) return d;
  double sum = 0.0;
  const size_t pixels = static_cast<size_t>(a.width) * a.height;
  for (size_t i = 0; i < pixels; ++i) {
    int pixel_max = 0;
    for (int c = 0; c < 3; ++c) {
      const int diff = std::abs(static_cast<int>(a.rgba[i * 4 + c]) - static_cast<int>(b.rgba[i * 4 + c]));
      pixel_max = std::max(pixel_max, diff);
      sum += diff;
    }
    d.max = std::max(d.max, pixel_max);
    if (pixel_max > pixel_tolerance) ++d.pixels_over;
  }
  d.mean = pixels ? sum / (3.0 * pixels) : 0.0;
  return d;
}

Image Difference(const Image& a, const Image& b) {
  Image d;
  d.width = std::min(a.width, b.width);
  d.height = std::min(a.height, b.height);
  d.rgba.assign(static_cast<size_t>(d.width) * d.height * 4, 255);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const int diff = std::abs(static_cast<int>(a.At(x, y)[c]) - static_cast<int>(b.At(x, y)[c]));
        d.rgba[(static_cast<size_t>(y) * d.width + x) * 4 + c] = static_cast<uint8_t>(std::min(255, 4 * diff));
      }
    }
  }
  return d;
}

}  // namespace avt::render
