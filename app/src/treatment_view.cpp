#include "avt/app/treatment_view.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "avt/render/colormap.h"

namespace avt::app {

double DefaultRange(const treatment::TreatmentMap& map, treatment::Quantity quantity) {
  if (quantity == map.params().band_quantity) return 2.0 * map.params().target;
  return std::max(map.MaxValue(quantity), 1e-6);
}

bool ElementColor(const treatment::TreatmentMap& map, size_t e, const TreatmentShading& shading, double range,
                  std::array<float, 3>* rgb) {
  if (shading.band) {
    if (!map.in_area(e)) {
      if (map.dwell(e) <= 0.0f) return false;
      const float grey = 0.45f;  // treated outside the area: neither under nor over, shown apart
      *rgb = {grey, grey, grey};
      return true;
    }
    const int band = map.BandOf(e);
    *rgb = render::Colormap(band < 0 ? 0.0f : band > 0 ? 1.0f : 0.5f);
    return true;
  }
  if (map.dwell(e) <= 0.0f) return false;
  const double v = map.Value(shading.quantity, e);
  *rgb = render::Colormap(static_cast<float>(std::clamp(v / range, 0.0, 1.0)));
  return true;
}

std::string ShadingLabel(const treatment::TreatmentMap& map, const TreatmentShading& shading) {
  char text[160];
  const auto& p = map.params();
  if (shading.band) {
    std::snprintf(text, sizeof text, "%s: target band %.2f-%.2f %s", treatment::QuantityLabel(p.band_quantity),
                  p.target * (1.0 - p.band), p.target * (1.0 + p.band), treatment::QuantityUnit(p.band_quantity));
  } else if (*treatment::QuantityUnit(shading.quantity)) {
    std::snprintf(text, sizeof text, "%s (%s)", treatment::QuantityLabel(shading.quantity),
                  treatment::QuantityUnit(shading.quantity));
  } else {
    std::snprintf(text, sizeof text, "%s", treatment::QuantityLabel(shading.quantity));
  }
  return text;
}

namespace {

struct Canvas {
  int w, h;
  std::vector<uint8_t> rgba;
  void Fill(int x0, int y0, int x1, int y1, const std::array<float, 3>& c) {
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y) {
      for (int x = std::max(0, x0); x < std::min(w, x1); ++x) Put(x, y, c);
    }
  }
  void Put(int x, int y, const std::array<float, 3>& c) {
    uint8_t* p = &rgba[(static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) * 4];
    for (int i = 0; i < 3; ++i) p[i] = static_cast<uint8_t>(std::lround(std::clamp(c[static_cast<size_t>(i)], 0.0f, 1.0f) * 255.0f));
    p[3] = 255;
  }
  // stb_easy_font's quads, `scale` px per unit, the text's top-left at (x, y)
  void Text(const std::string& s, int x, int y, float scale, const std::array<float, 3>& c) {
    static char buffer[99999];
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buffer, sizeof buffer);
    for (int q = 0; q < quads; ++q) {
      const float* v = reinterpret_cast<const float*>(buffer + q * 64);
      const float qx0 = v[0], qy0 = v[1], qx1 = v[8], qy1 = v[9];  // corners 0 and 2 (x, y, z, color)
      Fill(x + static_cast<int>(std::lround(scale * qx0)), y + static_cast<int>(std::lround(scale * qy0)),
           x + static_cast<int>(std::lround(scale * qx1)), y + static_cast<int>(std::lround(scale * qy1)), c);
    }
  }
};

}  // namespace

render::Image RenderTreatmentTopView(const treatment::TreatmentMap& map, const TreatmentShading& shading, int width) {
  const double range = shading.range > 0.0 ? shading.range : DefaultRange(map, shading.quantity);
  Eigen::AlignedBox2f box;
  for (const auto& c : map.corners()) box.extend(c.head<2>());
  const int margin = 30, legend = 190, title = 44, footer = 56;
  const float map_w = static_cast<float>(width - 2 * margin - legend);
  const float scale = map_w / std::max(box.sizes().x(), 1e-6f);
  const int map_h = static_cast<int>(std::ceil(box.sizes().y() * scale));
  Canvas canvas{width, title + map_h + footer + margin, {}};
  canvas.rgba.assign(static_cast<size_t>(canvas.w) * static_cast<size_t>(canvas.h) * 4, 255);
  const std::array<float, 3> ink{0.1f, 0.1f, 0.1f}, bare{0.86f, 0.87f, 0.89f};

  // the elements facing up (+z of W), nearest (highest) on top, filled by their edge functions
  std::vector<float> depth(static_cast<size_t>(canvas.w) * static_cast<size_t>(canvas.h),
                           -std::numeric_limits<float>::infinity());
  auto px = [&](const Eigen::Vector3f& c) {
    // x to the right, y up (rows grow downwards)
    return Eigen::Vector2f(margin + (c.x() - box.min().x()) * scale, title + (box.max().y() - c.y()) * scale);
  };
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.normal(e).z() <= 0.0f) continue;
    std::array<float, 3> rgb = bare;
    if (!ElementColor(map, e, shading, range, &rgb)) rgb = bare;
    const Eigen::Vector2f a = px(map.corners()[3 * e]), b = px(map.corners()[3 * e + 1]), c = px(map.corners()[3 * e + 2]);
    const float z = map.centroid(e).z();
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(canvas.w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(canvas.h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    auto edge = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q, float x, float y) {
      return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x());
    };
    const float area = edge(a, b, c.x(), c.y());
    if (std::abs(area) < 1e-12f) continue;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float sx = static_cast<float>(x) + 0.5f, sy = static_cast<float>(y) + 0.5f;
        const float w0 = edge(b, c, sx, sy) / area, w1 = edge(c, a, sx, sy) / area, w2 = edge(a, b, sx, sy) / area;
        if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
        float& d = depth[static_cast<size_t>(y) * static_cast<size_t>(canvas.w) + static_cast<size_t>(x)];
        if (z < d) continue;
        d = z;
        canvas.Put(x, y, rgb);
      }
    }
  }

  // the title, the legend, the coverage
  canvas.Text("Treatment map, top view of the workpiece: " + ShadingLabel(map, shading), margin, 14, 2.0f, ink);
  const int lx = width - legend + 20, ly0 = title + 10;
  char label[96];
  int next = ly0;  // the legend's rows, top down
  auto row = [&](const std::array<float, 3>& colour, const std::string& text) {
    canvas.Fill(lx, next, lx + 22, next + 22, colour);
    canvas.Text(text, lx + 30, next + 4, 1.6f, ink);
    next += 32;
  };
  if (shading.band) {
    const auto& p = map.params();
    const char* unit = treatment::QuantityUnit(p.band_quantity);
    std::snprintf(label, sizeof label, "over %.2f %s", p.target * (1.0 + p.band), unit);
    row(render::Colormap(1.0f), label);
    std::snprintf(label, sizeof label, "within +-%.0f%%", p.band * 100.0);
    row(render::Colormap(0.5f), label);
    std::snprintf(label, sizeof label, "under %.2f %s", p.target * (1.0 - p.band), unit);
    row(render::Colormap(0.0f), label);
    if (map.has_area()) row({0.45f, 0.45f, 0.45f}, "treated, outside");
  } else {
    const int ly1 = ly0 + std::clamp(map_h - 80, 100, 320);
    for (int y = ly0; y < ly1; ++y) {
      canvas.Fill(lx, y, lx + 22, y + 1, render::Colormap(static_cast<float>(ly1 - 1 - y) / static_cast<float>(ly1 - ly0 - 1)));
    }
    std::snprintf(label, sizeof label, "%.2f %s", range, treatment::QuantityUnit(shading.quantity));
    canvas.Text(label, lx + 30, ly0, 1.6f, ink);
    canvas.Text("0", lx + 30, ly1 - 12, 1.6f, ink);
    next = ly1 + 16;
  }
  row(bare, "untreated");

  const treatment::Coverage c = map.ComputeCoverage();
  std::snprintf(label, sizeof label, "%s %.4f m2: treated %.1f %%, within the band %.1f %%, under %.1f %%, over %.1f %%",
                map.has_area() ? "area to treat" : "whole workpiece", c.area_m2, 100.0 * c.treated, 100.0 * c.within,
                100.0 * c.under, 100.0 * c.over);
  canvas.Text(label, margin, title + map_h + 16, 1.6f, ink);
  std::snprintf(label, sizeof label, "pad %.0f mm, elements <= %.1f mm, contact from %.1f N; largest force x time %.2f N s",
                map.params().pad_diameter * 1e3, map.params().element_size * 1e3, map.params().contact_force,
                map.MaxValue(treatment::Quantity::kForceTime));
  canvas.Text(label, margin, title + map_h + 36, 1.6f, ink);

  render::Image image;
  image.width = canvas.w;
  image.height = canvas.h;
  image.rgba = std::move(canvas.rgba);
  return image;
}

}  // namespace avt::app
