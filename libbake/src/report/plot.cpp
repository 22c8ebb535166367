#include "report/plot.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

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
  OIIO::ImageBuf img(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT));
  const float bg[3] = {1, 1, 1}, axis[3] = {0.1f, 0.1f, 0.1f}, grid[3] = {0.85f, 0.85f, 0.85f},
              dot[3] = {0.15f, 0.35f, 0.8f}, front[3] = {0.85f, 0.2f, 0.1f};
  OIIO::ImageBufAlgo::fill(img, bg);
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
  bool textOk = true;
  const std::string font = fontPath.string();
  auto text = [&](int x, int y, const std::string& s, int size, const float* c,
                  OIIO::ImageBufAlgo::TextAlignX ax = OIIO::ImageBufAlgo::TextAlignX::Left) {
    if (!textOk || font.empty()) return;
    textOk =
        OIIO::ImageBufAlgo::render_text(img, x, y, s, size, font, OIIO::cspan<float>(c, 3), ax);
  };
  // Decades: grid lines and labels.
  for (int d = int(x0); d <= int(x1); ++d) {
    const int x = px(std::pow(10.0, d));
    OIIO::ImageBufAlgo::render_line(img, x, top, x, top + ph, OIIO::cspan<float>(grid, 3));
    text(x, top + ph + 24, fmt::format("1e{}", d), 16, axis,
         OIIO::ImageBufAlgo::TextAlignX::Center);
  }
  for (int d = int(y0); d <= int(y1); ++d) {
    const int y = py(std::pow(10.0, d));
    OIIO::ImageBufAlgo::render_line(img, left, y, left + pw, y, OIIO::cspan<float>(grid, 3));
    text(left - 10, y + 5, fmt::format("1e{}", d), 16, axis, OIIO::ImageBufAlgo::TextAlignX::Right);
  }
  OIIO::ImageBufAlgo::render_box(img, left, top, left + pw, top + ph, OIIO::cspan<float>(axis, 3));
  text(left, top - 25, title, 20, axis);
  text(left + pw / 2, H - 30, xLabel, 18, axis, OIIO::ImageBufAlgo::TextAlignX::Center);
  text(10, top - 5, yLabel, 18, axis);

  const std::vector<size_t> pf = paretoFront(points);
  for (size_t k = 1; k < pf.size(); ++k)
    OIIO::ImageBufAlgo::render_line(img, px(points[pf[k - 1]].seconds), py(points[pf[k - 1]].error),
                                    px(points[pf[k]].seconds), py(points[pf[k]].error),
                                    OIIO::cspan<float>(front, 3));
  int legendY = top + 10;
  for (size_t n = 0; n < valid.size(); ++n) {
    const size_t k = valid[n];
    const int x = px(points[k].seconds), y = py(points[k].error);
    const bool onFront = std::find(pf.begin(), pf.end(), k) != pf.end();
    OIIO::ImageBufAlgo::render_box(img, x - 3, y - 3, x + 3, y + 3, OIIO::cspan<float>(dot, 3),
                                   true);
    if (onFront)
      OIIO::ImageBufAlgo::render_box(img, x - 7, y - 7, x + 7, y + 7, OIIO::cspan<float>(front, 3));
    text(x + 6, y - 6, std::to_string(n + 1), 13, axis);
    text(left + pw + 20, legendY,
         fmt::format("{:>2} {}{}", n + 1, points[k].label, onFront ? "  *" : ""), 14,
         onFront ? front : axis);
    legendY += 19;
  }
  text(left + pw + 20, legendY + 10, "* / red: Pareto front", 14, front);
  if (!textOk && warning)
    *warning = "the plot was drawn without text: the font " + font + " did not load";
  render::FloatImage out;
  out.width = W;
  out.height = H;
  out.channels = 3;
  out.pixels.resize(size_t(W) * H * 3);
  img.get_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, out.pixels.data());
  render::writeImage(png, out, {render::PixelType::UInt8, "zip"});
}

}  // namespace bake
