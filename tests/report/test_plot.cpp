// The report's plot layout (libbake/src/report/plot.h): labels (ids or numbers) that overlap
// no other label, no point and stay inside the frame, however crowded the points; the SVG names
// every point and marks the Pareto front.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "report/plot.h"

namespace {

using bake::PlotPoint;

bool overlaps(double ax0, double ay0, double ax1, double ay1, double bx0, double by0, double bx1,
              double by1) {
  return ax0 < bx1 && bx0 < ax1 && ay0 < by1 && by0 < ay1;
}

std::vector<PlotPoint> crowd(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 0.15);
  std::vector<PlotPoint> p;
  for (size_t k = 0; k < n; ++k)
    p.push_back({std::string("technique_").append(std::to_string(k)).append("_ss4"),
                 std::pow(10.0, 0.5 + g(rng)), std::pow(10.0, -0.5 + g(rng)), k % 5 == 0});
  return p;
}

TEST(ReportPlot, LabelsOverlapNothingAndStayInTheFrame) {
  // Up to 120 points in one cluster: most labels are numbers, every box still disjoint from
  // every other (numbers included) and from every point.
  for (size_t n : {3u, 12u, 18u, 40u, 80u, 120u}) {
    const std::vector<PlotPoint> points = crowd(n, unsigned(n));
    const bake::PlotLayout l = bake::layoutErrorTimePlot(points);
    ASSERT_EQ(l.labels.size(), n);
    const double fx0 = l.left, fy0 = l.top, fx1 = l.width - l.right, fy1 = l.height - l.bottom;
    size_t numbered = 0;
    for (size_t i = 0; i < l.labels.size(); ++i) {
      const bake::PlotLabel& a = l.labels[i];
      numbered += a.numbered;
      EXPECT_GE(a.x, fx0) << a.text;
      EXPECT_LE(a.x + a.width, fx1) << a.text;
      EXPECT_GE(a.y, fy0) << a.text;
      EXPECT_LE(a.y + a.height, fy1) << a.text;
      for (size_t j = i + 1; j < l.labels.size(); ++j) {
        const bake::PlotLabel& b = l.labels[j];
        EXPECT_FALSE(overlaps(a.x, a.y, a.x + a.width, a.y + a.height, b.x, b.y, b.x + b.width,
                              b.y + b.height))
            << n << " points: " << a.text << " / " << b.text;
      }
      for (size_t k : l.shown) {
        const double x = l.px(points[k].time), y = l.py(points[k].error);
        EXPECT_FALSE(overlaps(a.x, a.y, a.x + a.width, a.y + a.height, x - 4, y - 4, x + 4, y + 4))
            << a.text << " covers point " << k;
      }
    }
    // With room enough, every label is its id.
    if (n <= 12) {
      EXPECT_EQ(numbered, 0u) << n;
    }
  }
}

TEST(ReportPlot, SvgNamesEveryPointAndRingsTheFront) {
  const std::vector<PlotPoint> points = crowd(18, 3);
  const std::string svg = bake::errorTimePlotSvg(points, {"title <&>", "x", "y"});
  EXPECT_NE(svg.find("title &lt;&amp;&gt;"), std::string::npos);
  const bake::PlotLayout l = bake::layoutErrorTimePlot(points);
  for (const bake::PlotLabel& b : l.labels) {
    std::string text(">");  // appended: "literal" + string warns (-Wrestrict)
    if (b.numbered) text.append(b.text).append(" ");
    text.append(points[b.point].label).append("<");
    EXPECT_NE(svg.find(text), std::string::npos) << points[b.point].label;
  }
  size_t pareto = 0;
  for (const PlotPoint& p : points) pareto += p.pareto;
  const std::regex ring("stroke=\"#d9331a\" stroke-width=\"1.5\"/>");
  EXPECT_EQ(size_t(std::distance(std::sregex_iterator(svg.begin(), svg.end(), ring),
                                 std::sregex_iterator())),
            pareto);
}

}  // namespace
