#include "report/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "oiio/canvas.h"

namespace bake {

namespace {

constexpr double kLabelSize = 13;                 // px
constexpr double kCharWidth = 0.62 * kLabelSize;  // DejaVu Sans averages 0.55 em; a margin
constexpr double kMarker = 4;                     // half side of a point's square
constexpr double kRing = 8;                       // half side of the Pareto ring

struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

std::string decadeLabel(int d) {
  if (d >= 0 && d <= 3) return fmt::format("{:g}", std::pow(10.0, d));
  if (d < 0 && d >= -3) return fmt::format("{:.{}f}", std::pow(10.0, d), -d);
  return fmt::format("1e{}", d);
}

// The leader of a label: from its point to the nearest point of its box.
std::array<double, 4> leaderOf(const PlotLabel& b, double x, double y) {
  return {x, y, std::clamp(x, b.x, b.x + b.width), std::clamp(y, b.y, b.y + b.height)};
}

struct Tick {
  double value;
  bool major;         // a decade
  std::string label;  // empty: a grid line only
};

// The grid of a log axis from 10^lo to 10^hi: every m·10^d (m = 1..9) inside it, the
// decades (m = 1) labelled, and m = 2 and 5 too where the axis spans at most two decades.
std::vector<Tick> ticksOf(double lo, double hi) {
  std::vector<Tick> t;
  const bool fewDecades = hi - lo <= 2 + 1e-9;
  for (int d = int(std::floor(lo)); d <= int(std::ceil(hi)); ++d)
    for (int m = 1; m <= 9; ++m) {
      const double v = m * std::pow(10.0, d), lv = std::log10(v);
      if (lv < lo - 1e-9 || lv > hi + 1e-9) continue;
      std::string label;
      if (m == 1)
        label = decadeLabel(d);
      else if (fewDecades && (m == 2 || m == 5))
        label = fmt::format("{:g}", v);
      t.push_back({v, m == 1, label});
    }
  return t;
}

// log10 of the nearest 1, 2 or 5 × 10^k at or below (down) or at or above 10^x.
double snapLog(double x, bool down) {
  const double d = std::floor(x);
  const double steps[] = {0, std::log10(2.0), std::log10(5.0), 1};
  if (down) {
    for (int k = 3; k >= 0; --k)
      if (d + steps[k] <= x + 1e-9) return d + steps[k];
    return d;
  }
  for (int k = 0; k <= 3; ++k)
    if (d + steps[k] >= x - 1e-9) return d + steps[k];
  return d + 1;
}

// The sorted Pareto points, for the front's line.
std::vector<size_t> frontOf(const std::vector<PlotPoint>& points, const PlotLayout& l) {
  std::vector<size_t> f;
  for (size_t k : l.shown)
    if (points[k].pareto) f.push_back(k);
  std::sort(f.begin(), f.end(), [&](size_t a, size_t b) {
    return points[a].time != points[b].time ? points[a].time < points[b].time
                                            : points[a].error > points[b].error;
  });
  return f;
}

}  // namespace

double PlotLayout::px(double s) const {
  const double pw = width - left - right;
  return left + (std::log10(s) - x0) / (x1 - x0) * pw;
}
double PlotLayout::py(double e) const {
  const double ph = height - top - bottom;
  return top + ph - (std::log10(e) - y0) / (y1 - y0) * ph;
}

std::string xmlEscape(const std::string& text) {
  std::string o;
  for (char c : text) switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += c;
    }
  return o;
}

namespace {

// The points shown (positive, finite coordinates) and the axes around them.
void layoutAxes(const std::vector<PlotPoint>& points, PlotLayout& l) {
  for (size_t k = 0; k < points.size(); ++k)
    if (points[k].time > 0 && points[k].error > 0 && std::isfinite(points[k].time) &&
        std::isfinite(points[k].error))
      l.shown.push_back(k);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (size_t k : l.shown) {
    x0 = std::min(x0, std::log10(points[k].time));
    x1 = std::max(x1, std::log10(points[k].time));
    y0 = std::min(y0, std::log10(points[k].error));
    y1 = std::max(y1, std::log10(points[k].error));
  }
  if (l.shown.empty()) x0 = y0 = -1, x1 = y1 = 0;
  // Axes from and to 1, 2 or 5 × 10^k around the points, at least a decade each (a
  // decade mark then in the range), a 0.03-decade margin keeping points off the frame.
  l.x0 = snapLog(x0 - 0.03, true), l.x1 = std::max(snapLog(x1 + 0.03, false), l.x0 + 1);
  l.y0 = snapLog(y0 - 0.03, true), l.y1 = std::max(snapLog(y1 + 0.03, false), l.y0 + 1);
}

// What a label must not cover: every marker, and the front's line as small boxes along it.
std::vector<Box> obstacles(const std::vector<PlotPoint>& points, const PlotLayout& l) {
  std::vector<Box> taken;
  for (size_t k : l.shown) {
    const double x = l.px(points[k].time), y = l.py(points[k].error);
    taken.push_back({x - kRing, y - kRing, x + kRing, y + kRing});
  }
  const std::vector<size_t> front = frontOf(points, l);
  for (size_t k = 1; k < front.size(); ++k) {
    const double ax = l.px(points[front[k - 1]].time), ay = l.py(points[front[k - 1]].error),
                 bx = l.px(points[front[k]].time), by = l.py(points[front[k]].error);
    const int steps = int(std::hypot(bx - ax, by - ay) / 4) + 1;
    for (int i = 0; i <= steps; ++i) {
      const double x = ax + (bx - ax) * i / steps, y = ay + (by - ay) * i / steps;
      taken.push_back({x - 1.5, y - 1.5, x + 1.5, y + 1.5});
    }
  }
  return taken;
}

// The first w × h box inside `frame` that overlaps nothing in `taken`, among a ring of
// offsets around the point (x, y) at growing distance, right of the point first. `ring`:
// the distance's factor (1: next to the point).
bool freeBox(double x, double y, double w, double h, const Box& frame,
             const std::vector<Box>& taken, Box* out, double* ring) {
  for (double r : {1.0, 2.0, 3.5, 5.0})
    for (int side = 0; side < 8; ++side) {
      const double gap = kRing * r;
      double bx = 0, by = 0;
      switch (side) {
        case 0:
          bx = x + gap, by = y - h / 2;
          break;  // right
        case 1:
          bx = x - gap - w, by = y - h / 2;
          break;  // left
        case 2:
          bx = x + gap / 2, by = y - gap - h;
          break;  // above right
        case 3:
          bx = x + gap / 2, by = y + gap;
          break;  // below right
        case 4:
          bx = x - gap / 2 - w, by = y - gap - h;
          break;  // above left
        case 5:
          bx = x - gap / 2 - w, by = y + gap;
          break;  // below left
        case 6:
          bx = x - w / 2, by = y - gap - h;
          break;  // above
        default:
          bx = x - w / 2, by = y + gap;
          break;  // below
      }
      const Box b{bx, by, bx + w, by + h};
      if (b.x0 < frame.x0 + 2 || b.x1 > frame.x1 - 2 || b.y0 < frame.y0 + 2 || b.y1 > frame.y1 - 2)
        continue;
      if (std::any_of(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); }))
        continue;
      *out = b;
      *ring = r;
      return true;
    }
  return false;
}

// The free w × h box inside `frame` nearest the point (x, y), on a 4-pixel grid over the
// whole frame: where no ring around the point has room.
bool nearestFreeBox(double x, double y, double w, double h, const Box& frame,
                    const std::vector<Box>& taken, Box* out) {
  double best = INFINITY;
  for (double by = frame.y0 + 2; by + h <= frame.y1 - 2; by += 4)
    for (double bx = frame.x0 + 2; bx + w <= frame.x1 - 2; bx += 4) {
      const double d = std::hypot(bx + w / 2 - x, by + h / 2 - y);
      if (d >= best) continue;
      const Box b{bx, by, bx + w, by + h};
      if (std::any_of(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); }))
        continue;
      best = d;
      *out = b;
    }
  return std::isfinite(best);
}

PlotLayout layoutWithMargin(const std::vector<PlotPoint>& points, int right) {
  PlotLayout l;
  l.right = right;
  layoutAxes(points, l);
  const Box frame{double(l.left), double(l.top), double(l.width - l.right),
                  double(l.height - l.bottom)};
  std::vector<Box> taken = obstacles(points, l);
  // Place the Pareto points' labels first (they matter most), then the others by time.
  std::vector<size_t> order = l.shown;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return points[a].pareto && !points[b].pareto; });
  int number = 0;
  for (size_t k : order) {
    const double x = l.px(points[k].time), y = l.py(points[k].error);
    auto tryPlace = [&](const std::string& text, PlotLabel* out) {
      const double w = kCharWidth * double(text.size()) + 2, h = kLabelSize + 2;
      Box b{};
      double r = 0;
      if (!freeBox(x, y, w, h, frame, taken, &b, &r)) return false;
      taken.push_back(b);
      *out = {k, text, b.x0, b.y0, w, h, false, r > 1};
      return true;
    };
    PlotLabel label;
    if (tryPlace(points[k].label, &label)) {
      l.labels.push_back(label);
      continue;
    }
    const std::string num = std::to_string(++number);
    if (!tryPlace(num, &label)) {
      // No room near the point even for the number: the nearest free place in the frame,
      // joined by a leader; in a frame full to the last pixel, none (the list names it).
      const double w = kCharWidth * double(num.size()) + 2, h = kLabelSize + 2;
      Box b{};
      if (!nearestFreeBox(x, y, w, h, frame, taken, &b)) continue;
      taken.push_back(b);
      label = {k, num, b.x0, b.y0, w, h, true, true};
    }
    label.numbered = true;
    l.labels.push_back(label);
  }
  return l;
}

}  // namespace

PlotLayout layoutErrorTimePlot(const std::vector<PlotPoint>& points) {
  // The list of the numbered labels' ids beside the frame needs 260 px.
  PlotLayout l = layoutWithMargin(points, 40);
  if (std::any_of(l.labels.begin(), l.labels.end(), [](const PlotLabel& b) { return b.numbered; }))
    l = layoutWithMargin(points, 300);
  return l;
}

namespace {

// The grid lines and tick labels of both axes, and the frame.
std::string svgGrid(const PlotLayout& l) {
  const int pw = l.width - l.left - l.right, ph = l.height - l.top - l.bottom;
  std::string s;
  for (const Tick& t : ticksOf(l.x0, l.x1)) {
    const double x = l.px(t.value);
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"{3}\"/>\n",
                     x, l.top, l.top + ph, t.major ? "#d0d0d0" : "#efefef");
    if (!t.label.empty())
      s += fmt::format(
          "<text x=\"{:.1f}\" y=\"{}\" font-size=\"{}\" text-anchor=\"middle\">{}</text>\n", x,
          l.top + ph + 22, t.major ? 14 : 11, t.label);
  }
  for (const Tick& t : ticksOf(l.y0, l.y1)) {
    const double y = l.py(t.value);
    s += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"{3}\"/>\n",
                     l.left, y, l.left + pw, t.major ? "#d0d0d0" : "#efefef");
    if (!t.label.empty())
      s += fmt::format(
          "<text x=\"{}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"end\">{}</text>\n",
          l.left - 8, y + 5, t.major ? 14 : 11, t.label);
  }
  s += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#1a1a1a\"/>\n",
      l.left, l.top, pw, ph);
  return s;
}

// The labels (with their leader lines), the legend, and the numbered labels' ids beside
// the frame.
std::string svgLabels(const std::vector<PlotPoint>& points, const PlotLayout& l) {
  std::string s;
  for (const PlotLabel& lb : l.labels)
    if (lb.leader) {
      const auto [ax, ay, bx, by] =
          leaderOf(lb, l.px(points[lb.point].time), l.py(points[lb.point].error));
      s += fmt::format(
          "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#999999\" "
          "stroke-width=\"0.8\"/>\n",
          ax, ay, bx, by);
    }
  for (const PlotLabel& lb : l.labels)
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" fill=\"{}\">{}</text>\n",
                     lb.x + 1, lb.y + lb.height - 3, kLabelSize,
                     points[lb.point].pareto ? "#d9331a" : "#1a1a1a", xmlEscape(lb.text));
  // The legend above the frame's right end; the numbered labels' ids beside the frame.
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"13\" fill=\"#d9331a\" text-anchor=\"end\">red ring and "
      "line: Pareto front</text>\n",
      l.width - l.right, l.top - 8);
  double ly = l.top + 14;
  const double lx = l.width - l.right + 16;
  for (const PlotLabel& lb : l.labels)
    if (lb.numbered) {
      s +=
          fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" fill=\"{}\">{} {}</text>\n",
                      lx, ly, points[lb.point].pareto ? "#d9331a" : "#1a1a1a", lb.text,
                      xmlEscape(points[lb.point].label));
      ly += 18;
    }
  return s;
}

}  // namespace

std::string errorTimePlotSvg(const std::vector<PlotPoint>& points, const PlotText& text) {
  const PlotLayout l = layoutErrorTimePlot(points);
  const int pw = l.width - l.left - l.right, ph = l.height - l.top - l.bottom;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"DejaVu Sans, Verdana, sans-serif\">\n<rect width=\"{0}\" "
      "height=\"{1}\" fill=\"white\"/>\n",
      l.width, l.height);
  s += svgGrid(l);
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"18\">{}</text>\n", l.left, l.top - 25,
                   xmlEscape(text.title));
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n",
                   l.left + pw / 2, l.height - 30, xmlEscape(text.xLabel));
  s += fmt::format(
      "<text transform=\"translate(24 {}) rotate(-90)\" font-size=\"15\" "
      "text-anchor=\"middle\">{}</text>\n",
      l.top + ph / 2, xmlEscape(text.yLabel));
  const std::vector<size_t> front = frontOf(points, l);
  if (front.size() > 1) {
    s += "<polyline fill=\"none\" stroke=\"#d9331a\" stroke-width=\"1.5\" points=\"";
    for (size_t k : front)
      s += fmt::format("{:.1f},{:.1f} ", l.px(points[k].time), l.py(points[k].error));
    s += "\"/>\n";
  }
  for (size_t k : l.shown) {
    const double x = l.px(points[k].time), y = l.py(points[k].error);
    s += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{}\" fill=\"#2659cc\"><title>{}: "
        "{:.4g}, {:.4g}</title></rect>\n",
        x - kMarker, y - kMarker, 2 * kMarker, 2 * kMarker, xmlEscape(points[k].label),
        points[k].time, points[k].error);
    if (points[k].pareto)
      s += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{}\" height=\"{}\" fill=\"none\" "
          "stroke=\"#d9331a\" stroke-width=\"1.5\"/>\n",
          x - kRing + 1, y - kRing + 1, 2 * kRing - 2, 2 * kRing - 2);
  }
  s += svgLabels(points, l);
  s += "</svg>\n";
  return s;
}

render::FloatImage errorTimePlotImage(const std::vector<PlotPoint>& points, const PlotText& text,
                                      const std::filesystem::path& fontPath, std::string* warning) {
  using Colour = render::Canvas::Colour;
  using AX = render::Canvas::Align;
  const PlotLayout l = layoutErrorTimePlot(points);
  const int W = l.width, H = l.height, pw = W - l.left - l.right, ph = H - l.top - l.bottom;
  render::Canvas img;
  img.width = W;
  img.height = H;
  const Colour axis{0.1f, 0.1f, 0.1f}, grid{0.85f, 0.85f, 0.85f}, dot{0.15f, 0.35f, 0.8f},
      red{0.85f, 0.2f, 0.1f}, minor{0.94f, 0.94f, 0.94f}, leaderColour{0.6f, 0.6f, 0.6f};
  auto draw = [&](double x, double y, const std::string& s, int size, const Colour& c,
                  AX ax = AX::Left) {
    img.text(int(std::lround(x)), int(std::lround(y)), s, size, c, ax);
  };
  for (const Tick& t : ticksOf(l.x0, l.x1)) {
    const int x = int(std::lround(l.px(t.value)));
    img.line(x, l.top, x, l.top + ph, t.major ? grid : minor);
    if (!t.label.empty()) draw(x, l.top + ph + 22, t.label, t.major ? 14 : 11, axis, AX::Center);
  }
  for (const Tick& t : ticksOf(l.y0, l.y1)) {
    const int y = int(std::lround(l.py(t.value)));
    img.line(l.left, y, l.left + pw, y, t.major ? grid : minor);
    if (!t.label.empty()) draw(l.left - 8, y + 5, t.label, t.major ? 14 : 11, axis, AX::Right);
  }
  img.box(l.left, l.top, l.left + pw, l.top + ph, axis);
  draw(l.left, l.top - 25, text.title, 18, axis);
  draw(l.left + pw / 2, H - 30, text.xLabel, 15, axis, AX::Center);
  draw(8, l.top - 8, text.yLabel, 15, axis);
  const std::vector<size_t> front = frontOf(points, l);
  for (size_t k = 1; k < front.size(); ++k)
    img.line(int(std::lround(l.px(points[front[k - 1]].time))),
             int(std::lround(l.py(points[front[k - 1]].error))),
             int(std::lround(l.px(points[front[k]].time))),
             int(std::lround(l.py(points[front[k]].error))), red);
  for (size_t k : l.shown) {
    const int x = int(std::lround(l.px(points[k].time))),
              y = int(std::lround(l.py(points[k].error))), m = int(kMarker), r = int(kRing) - 1;
    img.box(x - m, y - m, x + m, y + m, dot, true);
    if (points[k].pareto) img.box(x - r, y - r, x + r, y + r, red);
  }
  for (const PlotLabel& lb : l.labels)
    if (lb.leader) {
      const auto [ax, ay, bx, by] =
          leaderOf(lb, l.px(points[lb.point].time), l.py(points[lb.point].error));
      img.line(int(std::lround(ax)), int(std::lround(ay)), int(std::lround(bx)),
               int(std::lround(by)), leaderColour);
    }
  for (const PlotLabel& lb : l.labels)
    draw(lb.x + 1, lb.y + lb.height - 3, lb.text, int(kLabelSize),
         points[lb.point].pareto ? red : axis);
  draw(W - l.right, l.top - 8, "red ring and line: Pareto front", 13, red, AX::Right);
  double ly = l.top + 14;
  const double lx = W - l.right + 16;
  for (const PlotLabel& lb : l.labels)
    if (lb.numbered) {
      draw(lx, ly, lb.text + " " + points[lb.point].label, 13,
           points[lb.point].pareto ? red : axis);
      ly += 18;
    }
  bool textDrawn = false;
  render::FloatImage out = render::rasterize(img, fontPath, &textDrawn);
  if (!textDrawn && warning && !fontPath.empty())
    *warning = "the plot was drawn without text: the font " + fontPath.string() + " did not load";
  return out;
}

}  // namespace bake
