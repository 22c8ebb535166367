#include "report/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "render/canvas.h"
#include "render/image_io.h"

namespace bake {

std::vector<size_t> paretoFront(const std::vector<PlotPoint>& points) {
  std::vector<size_t> order;
  for (size_t k = 0; k < points.size(); ++k)
    if (points[k].seconds > 0 && points[k].error > 0) order.push_back(k);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return points[a].seconds != points[b].seconds ? points[a].seconds < points[b].seconds
                                                  : points[a].error < points[b].error;
  });
  std::vector<size_t> front;
  double best = INFINITY;
  for (size_t k : order)
    if (points[k].error < best) {
      front.push_back(k);
      best = points[k].error;
    }
  return front;
}

void writeErrorTimePlot(const std::filesystem::path& png, const std::vector<PlotPoint>& points,
                        const std::string& title, const std::string& xLabel,
                        const std::string& yLabel, const std::filesystem::path& fontPath,
                        std::string* warning) {
  const int W = 1100, H = 760, left = 110, right = 330, top = 60, bottom = 90;
  using Colour = render::Canvas::Colour;
  using Align = render::Canvas::Align;
  render::Canvas img;
  img.width = W;
  img.height = H;
  const Colour axis{0.1f, 0.1f, 0.1f}, grid{0.85f, 0.85f, 0.85f}, dot{0.15f, 0.35f, 0.8f},
      front{0.85f, 0.2f, 0.1f};
  std::vector<size_t> valid;
  for (size_t k = 0; k < points.size(); ++k)
    if (points[k].seconds > 0 && points[k].error > 0) valid.push_back(k);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (size_t k : valid) {
    x0 = std::min(x0, std::log10(points[k].seconds));
    x1 = std::max(x1, std::log10(points[k].seconds));
    y0 = std::min(y0, std::log10(points[k].error));
    y1 = std::max(y1, std::log10(points[k].error));
  }
  if (valid.empty()) x0 = y0 = -1, x1 = y1 = 0;
  x0 = std::floor(x0), x1 = std::max(std::ceil(x1), x0 + 1);
  y0 = std::floor(y0), y1 = std::max(std::ceil(y1), y0 + 1);
  const int pw = W - left - right, ph = H - top - bottom;
  auto px = [&](double s) {
    return left + int(std::lround((std::log10(s) - x0) / (x1 - x0) * pw));
  };
  auto py = [&](double e) {
    return top + ph - int(std::lround((std::log10(e) - y0) / (y1 - y0) * ph));
  };
  auto text = [&](int x, int y, const std::string& s, int size, const Colour& c,
                  Align ax = Align::Left) { img.text(x, y, s, size, c, ax); };
  // Decades: grid lines and labels.
  for (int d = int(x0); d <= int(x1); ++d) {
    const int x = px(std::pow(10.0, d));
    img.line(x, top, x, top + ph, grid);
    text(x, top + ph + 24, fmt::format("1e{}", d), 16, axis,
         Align::Center);
  }
  for (int d = int(y0); d <= int(y1); ++d) {
    const int y = py(std::pow(10.0, d));
    img.line(left, y, left + pw, y, grid);
    text(left - 10, y + 5, fmt::format("1e{}", d), 16, axis, Align::Right);
  }
  img.box(left, top, left + pw, top + ph, axis);
  text(left, top - 25, title, 20, axis);
  text(left + pw / 2, H - 30, xLabel, 18, axis, Align::Center);
  text(10, top - 5, yLabel, 18, axis);

  const std::vector<size_t> pf = paretoFront(points);
  for (size_t k = 1; k < pf.size(); ++k)
    img.line(px(points[pf[k - 1]].seconds), py(points[pf[k - 1]].error),
                                    px(points[pf[k]].seconds), py(points[pf[k]].error),
                                    front);
  int legendY = top + 10;
  for (size_t n = 0; n < valid.size(); ++n) {
    const size_t k = valid[n];
    const int x = px(points[k].seconds), y = py(points[k].error);
    const bool onFront = std::find(pf.begin(), pf.end(), k) != pf.end();
    img.box(x - 3, y - 3, x + 3, y + 3, dot,
                                   true);
    if (onFront)
      img.box(x - 7, y - 7, x + 7, y + 7, front);
    text(x + 6, y - 6, std::to_string(n + 1), 13, axis);
    text(left + pw + 20, legendY,
         fmt::format("{:>2} {}{}", n + 1, points[k].label, onFront ? "  *" : ""), 14,
         onFront ? front : axis);
    legendY += 19;
  }
  text(left + pw + 20, legendY + 10, "* / red: Pareto front", 14, front);
  bool textDrawn = false;
  const render::FloatImage out = render::rasterize(img, fontPath, &textDrawn);
  if (!textDrawn && warning && !fontPath.empty())
    *warning = "the plot was drawn without text: the font " + fontPath.string() + " did not load";
  render::writeImage(png, out, {render::PixelType::UInt8, "zip"});
}

}  // namespace bake
