#include "avt/plot/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include "avt/base/error.h"

namespace avt::plot {

namespace {

constexpr int kLeft = 64, kRight = 24, kTop = 56, kBottom = 46, kGap = 34;

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), pixels_(static_cast<size_t>(w * h * 3), 255) {}
  void Set(int x, int y, Color c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    auto* p = &pixels_[static_cast<size_t>((y * w_ + x) * 3)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void Fill(int x0, int y0, int x1, int y1, Color c) {
    for (int y = std::max(0, y0); y <= std::min(h_ - 1, y1); ++y) {
      for (int x = std::max(0, x0); x <= std::min(w_ - 1, x1); ++x) Set(x, y, c);
    }
  }
  // a 2 px line; `dash` > 0 leaves gaps of that length
  void Line(double x0, double y0, double x1, double y1, Color c, int dash = 0) {
    const double length = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(std::ceil(length * 2)));
    for (int i = 0; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      if (dash > 0 && static_cast<int>(s * length / dash) % 2 == 1) continue;
      const int x = static_cast<int>(std::lround(x0 + s * (x1 - x0)));
      const int y = static_cast<int>(std::lround(y0 + s * (y1 - y0)));
      Fill(x, y, x + 1, y + 1, c);
    }
  }
  // stb's vector font, scaled: about 7 px per line at scale 1
  void Text(double x, double y, const std::string& text, Color c, double scale = 1.5) {
    static char buffer[64 * 1024];
    unsigned char color[4] = {c.r, c.g, c.b, 255};
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), color, buffer, sizeof buffer);
    const float* v = reinterpret_cast<const float*>(buffer);
    for (int q = 0; q < quads; ++q) {
      const float* quad = v + q * 16;  // 4 vertices of x, y, z, colour
      const double qx0 = quad[0], qy0 = quad[1], qx1 = quad[8], qy1 = quad[9];
      Fill(static_cast<int>(std::lround(x + qx0 * scale)), static_cast<int>(std::lround(y + qy0 * scale)),
           static_cast<int>(std::lround(x + qx1 * scale)) - 1, static_cast<int>(std::lround(y + qy1 * scale)) - 1, c);
    }
  }
  static double TextWidth(const std::string& text, double scale = 1.5) {
    return stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
  }
  bool Write(const std::filesystem::path& file) const {
    return stbi_write_png(file.string().c_str(), w_, h_, 3, pixels_.data(), w_ * 3) != 0;
  }

 private:
  int w_, h_;
  std::vector<uint8_t> pixels_;
};

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void Finish(double pad_fraction) {
    if (!(lo <= hi)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) {
      const double m = std::max(1e-3, std::abs(lo) * 0.1);
      lo -= m;
      hi += m;
    }
    const double pad = (hi - lo) * pad_fraction;
    lo -= pad;
    hi += pad;
  }
};

// about five round tick values over [lo, hi]
std::vector<double> Ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

std::string Label(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace

void WritePng(const Figure& figure, const std::filesystem::path& file) {
  const int panels = std::max<int>(1, static_cast<int>(figure.panels.size()));
  const int plot_w = figure.width - kLeft - kRight;
  int panel_h = figure.panel_height;
  Range xr;
  for (const auto& p : figure.panels) {
    for (const auto& s : p.series) {
      for (double x : s.x) xr.Add(x);
    }
  }
  xr.Finish(figure.equal_aspect ? 0.05 : 0.0);
  std::vector<Range> yr(static_cast<size_t>(panels));
  for (int i = 0; i < static_cast<int>(figure.panels.size()); ++i) {
    for (const auto& s : figure.panels[static_cast<size_t>(i)].series) {
      for (double y : s.y) yr[static_cast<size_t>(i)].Add(y);
    }
    for (const auto& m : figure.panels[static_cast<size_t>(i)].markers) yr[static_cast<size_t>(i)].Add(m.y);
    yr[static_cast<size_t>(i)].Finish(0.08);
  }
  if (figure.equal_aspect && !figure.panels.empty()) {
    // same metres per pixel on both axes: widen the narrower range
    Range& y = yr[0];
    const double sx = (xr.hi - xr.lo) / plot_w, sy = (y.hi - y.lo) / panel_h;
    if (sx > sy) {
      const double c = 0.5 * (y.lo + y.hi);
      y.lo = c - 0.5 * sx * panel_h;
      y.hi = c + 0.5 * sx * panel_h;
    } else {
      const double c = 0.5 * (xr.lo + xr.hi);
      xr.lo = c - 0.5 * sy * plot_w;
      xr.hi = c + 0.5 * sy * plot_w;
    }
  }
  const int height = kTop + panels * panel_h + (panels - 1) * kGap + kBottom;
  Canvas canvas(figure.width, height);
  canvas.Text(kLeft, 12, figure.title, kBlack, 2.0);

  for (int i = 0; i < static_cast<int>(figure.panels.size()); ++i) {
    const Panel& p = figure.panels[static_cast<size_t>(i)];
    const Range& y = yr[static_cast<size_t>(i)];
    const int top = kTop + i * (panel_h + kGap), bottom = top + panel_h;
    auto X = [&](double v) { return kLeft + (v - xr.lo) / (xr.hi - xr.lo) * plot_w; };
    auto Y = [&](double v) { return bottom - (v - y.lo) / (y.hi - y.lo) * panel_h; };
    // grid and ticks
    for (double t : Ticks(y.lo, y.hi)) {
      for (int x = kLeft; x < kLeft + plot_w; x += 4) canvas.Set(x, static_cast<int>(Y(t)), {225, 225, 225});
      const std::string label = Label(t);
      canvas.Text(kLeft - 8 - Canvas::TextWidth(label), Y(t) - 5, label, kGray);
    }
    for (double t : Ticks(xr.lo, xr.hi)) {
      for (int yy = top; yy < bottom; yy += 4) canvas.Set(static_cast<int>(X(t)), yy, {225, 225, 225});
      if (i + 1 == panels) canvas.Text(X(t) - Canvas::TextWidth(Label(t)) / 2, bottom + 8, Label(t), kGray);
    }
    canvas.Text(kLeft, top - 14, p.ylabel, kBlack);
    // markers, then series
    for (const auto& m : p.markers) canvas.Line(kLeft, Y(m.y), kLeft + plot_w, Y(m.y), m.color, 6);
    for (const auto& s : p.series) {
      for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
        if (!std::isfinite(s.y[k]) || !std::isfinite(s.x[k])) continue;
        if (s.markers) {
          canvas.Fill(static_cast<int>(X(s.x[k])) - 4, static_cast<int>(Y(s.y[k])) - 4, static_cast<int>(X(s.x[k])) + 4,
                      static_cast<int>(Y(s.y[k])) + 4, s.color);
        } else if (k > 0 && std::isfinite(s.y[k - 1]) && std::isfinite(s.x[k - 1])) {
          canvas.Line(X(s.x[k - 1]), Y(s.y[k - 1]), X(s.x[k]), Y(s.y[k]), s.color, s.dashed ? 5 : 0);
        }
      }
    }
    // frame
    canvas.Line(kLeft, top, kLeft + plot_w, top, kBlack);
    canvas.Line(kLeft, bottom, kLeft + plot_w, bottom, kBlack);
    canvas.Line(kLeft, top, kLeft, bottom, kBlack);
    canvas.Line(kLeft + plot_w, top, kLeft + plot_w, bottom, kBlack);
    // legend, top right
    double ly = top + 6;
    for (const auto& s : p.series) {
      if (s.name.empty()) continue;
      const double lx = kLeft + plot_w - 12 - Canvas::TextWidth(s.name) - 30;
      if (s.markers) {
        canvas.Fill(static_cast<int>(lx) + 7, static_cast<int>(ly) + 1, static_cast<int>(lx) + 15, static_cast<int>(ly) + 9,
                    s.color);
      } else {
        canvas.Line(lx, ly + 5, lx + 22, ly + 5, s.color, s.dashed ? 5 : 0);
      }
      canvas.Text(lx + 28, ly, s.name, kBlack);
      ly += 14;
    }
    for (const auto& m : p.markers) {
      if (m.name.empty()) continue;
      const double lx = kLeft + plot_w - 12 - Canvas::TextWidth(m.name) - 30;
      canvas.Line(lx, ly + 5, lx + 22, ly + 5, m.color, 6);
      canvas.Text(lx + 28, ly, m.name, kBlack);
      ly += 14;
    }
  }
  canvas.Text(kLeft + plot_w / 2 - Canvas::TextWidth(figure.xlabel) / 2, height - 20, figure.xlabel, kBlack);
  std::error_code ec;
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path(), ec);
  if (!canvas.Write(file)) throw ConfigError(file.string(), "", "cannot write the plot");
}

}  // namespace avt::plot
