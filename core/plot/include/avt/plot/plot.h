// PNG line plots for run reports.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace avt::plot {

struct Color {
  uint8_t r = 0, g = 0, b = 0;
};

inline constexpr Color kBlue{31, 119, 180};
inline constexpr Color kRed{214, 39, 40};
inline constexpr Color kGreen{44, 160, 44};
inline constexpr Color kOrange{255, 127, 14};
inline constexpr Color kGray{110, 110, 110};
inline constexpr Color kBlack{20, 20, 20};
inline constexpr Color kMagenta{200, 40, 200};

struct Series {
  std::string name;  // in the legend; empty: not listed
  std::vector<double> x, y;
  Color color = kBlue;
  bool dashed = false;
  bool markers = false;  // draw each point as a square instead of joining them
};

struct Marker {  // a horizontal line across the panel
  std::string name;
  double y = 0.0;
  Color color = kGray;
};

struct Panel {
  std::string ylabel;
  std::vector<Series> series;
  std::vector<Marker> markers;
};

struct Figure {
  std::string title;
  std::string xlabel;
  std::vector<Panel> panels;  // stacked top to bottom, sharing the x axis
  int width = 960;
  int panel_height = 200;
  bool equal_aspect = false;  // one panel whose x and y have the same scale (a top view)
};

// Renders the figure and writes it; throws avt::ConfigError naming the file on failure.
void WritePng(const Figure& figure, const std::filesystem::path& file);

}  // namespace avt::plot
