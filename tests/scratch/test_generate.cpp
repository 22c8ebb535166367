// Pit sets (libscratch/generate.h): ranges, orientation, reproducibility, counts by
// coverage, blue-noise placement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "cgal/periodic_lloyd.h"
#include "scratch/generate.h"

namespace {

using scratch::GenerateOptions;
using scratch::PitDistribution;
using scratch::Range;

constexpr double kPi = std::numbers::pi;

scratch::Relaxation cgalRelax(int iterations = 8) {
  return [iterations](std::vector<scratch::Vec2>& c) {
    std::vector<render::TorusPoint> p(c.size());
    for (size_t i = 0; i < c.size(); ++i) p[i] = {c[i].x, c[i].y};
    render::relaxPeriodicLloyd(p, iterations);
    for (size_t i = 0; i < c.size(); ++i) c[i] = {p[i][0], p[i][1]};
  };
}

TEST(Generate, PitsAreReproducibleAndPrefixStable) {
  PitDistribution d;
  d.radius = {0.001, 0.01, true};
  GenerateOptions a, b;
  a.count = 100;
  b.count = 300;
  a.seed = b.seed = 42;
  const auto pa = scratch::generatePits(d, a), pb = scratch::generatePits(d, b);
  ASSERT_EQ(pa.size(), 100u);
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].centre.x, pb[i].centre.x);
    EXPECT_EQ(pa[i].radius, pb[i].radius);
  }
  b.seed = 43;
  EXPECT_NE(scratch::generatePits(d, b)[0].centre.x, pa[0].centre.x);
}

TEST(Generate, ParametersStayInTheirRanges) {
  PitDistribution d;
  d.radius = {0.001, 0.016, true};
  d.depth = {0.3, 0.9, false};
  d.stretch = {2, 20, false};
  std::vector<double> radii;
  for (uint64_t i = 0; i < 20000; ++i) {
    const scratch::Pit p = scratch::drawPit(d, 9, i);
    ASSERT_GE(p.radius, 0.001);
    ASSERT_LE(p.radius, 0.016);
    ASSERT_GE(p.depth, 0.3);
    ASSERT_LE(p.depth, 0.9);
    ASSERT_GE(p.stretch, 2);
    ASSERT_LE(p.stretch, 20);
    ASSERT_GE(p.angle, 0);
    ASSERT_LT(p.angle, kPi);
    ASSERT_TRUE(p.centre.x >= 0 && p.centre.x < 1 && p.centre.y >= 0 && p.centre.y < 1);
    radii.push_back(p.radius);
  }
  // Log-uniform: the median is the geometric mean sqrt(lo hi) = 0.004 (uniform: 0.0085).
  std::nth_element(radii.begin(), radii.begin() + 10000, radii.end());
  EXPECT_NEAR(radii[10000], 0.004, 0.0002);
  // E[π s r²] against the sample mean.
  double mean = 0;
  for (uint64_t i = 0; i < 200000; ++i) {
    const scratch::Pit p = scratch::drawPit(d, 9, i);
    mean += kPi * p.stretch * p.radius * p.radius;
  }
  mean /= 200000;
  EXPECT_NEAR(mean / scratch::expectedArea(d), 1, 0.02);
}

TEST(Generate, BrushedAnglesFollowTheAngleAndJitter) {
  PitDistribution d;
  d.orientation = scratch::Orientation::Brushed;
  d.angle = Range::fixed(0.5);
  d.jitter = {-0.1, 0.1, false};
  double lo = 10, hi = -10;
  for (uint64_t i = 0; i < 5000; ++i) {
    const double a = scratch::drawPit(d, 1, i).angle;
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GE(lo, 0.4);
  EXPECT_LE(hi, 0.6);
  EXPECT_LT(lo, 0.41);  // the jitter is used in full
  EXPECT_GT(hi, 0.59);
}

TEST(Generate, CoverageByRandomPlacementIsTheSmallestCount) {
  PitDistribution d;
  d.radius = {0.01, 0.03, false};
  GenerateOptions o;
  o.coverage = 0.5;
  o.coverageGrid = 512;
  o.seed = 3;
  scratch::GenerateReport report;
  const auto pits = scratch::generatePits(d, o, &report);
  ASSERT_GT(pits.size(), 10u);
  EXPECT_EQ(report.count, pits.size());
  EXPECT_GE(report.coverage, 0.5);
  // One pit fewer does not reach it.
  scratch::CoverageGrid grid(512);
  for (size_t i = 0; i + 1 < pits.size(); ++i) grid.add(scratch::PitShape(pits[i]));
  EXPECT_LT(grid.fraction(), 0.5);
  grid.add(scratch::PitShape(pits.back()));
  EXPECT_DOUBLE_EQ(grid.fraction(), report.coverage);
  // About the count the Boolean model predicts: log(1 - c) / log(1 - E[a]).
  const double expected = std::log(0.5) / std::log1p(-scratch::expectedArea(d));
  EXPECT_NEAR(double(pits.size()) / expected, 1, 0.15);
}

TEST(Generate, FullCoverageCarvesEveryCell) {
  PitDistribution d;
  d.radius = Range::fixed(0.05);
  GenerateOptions o;
  o.coverage = 1.0;
  o.coverageGrid = 128;
  scratch::GenerateReport report;
  scratch::generatePits(d, o, &report);
  EXPECT_EQ(report.coverage, 1.0);
}

TEST(Generate, CoverageByBlueNoiseLandsWithinHalfAPercent) {
  PitDistribution d;
  d.radius = {0.02, 0.04, false};  // a few hundred pits: CGAL is slow under the sanitizers
  for (const double c : {0.3, 0.85}) {
    GenerateOptions o;
    o.coverage = c;
    o.coverageGrid = 512;
    o.placement = scratch::Placement::BlueNoise;
    o.relax = cgalRelax();
    scratch::GenerateReport report;
    const auto pits = scratch::generatePits(d, o, &report);
    EXPECT_NEAR(report.coverage, c, 0.005) << c;
    EXPECT_LE(report.relaxRounds, 16);
    // Spread evenly: fewer pits than uniform placement needs for the same coverage
    // (overlaps are what blue noise avoids).
    GenerateOptions u = o;
    u.placement = scratch::Placement::Random;
    EXPECT_LT(pits.size(), scratch::generatePits(d, u).size()) << c;
  }
}

TEST(Generate, RefusalsNameTheNumbers) {
  auto message = [](const PitDistribution& d, GenerateOptions o) {
    try {
      scratch::generatePits(d, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PitDistribution d;
  GenerateOptions o;
  o.count = 10;
  d.radius = Range::fixed(0);
  EXPECT_NE(message(d, o).find("radius 0"), std::string::npos);
  d.radius = Range::fixed(0.3);
  d.stretch = {1, 2, false};
  const std::string half = message(d, o);
  EXPECT_NE(half.find("0.3 * 2 = 0.6"), std::string::npos) << half;
  d = PitDistribution{};
  d.stretch = Range::fixed(0.5);
  EXPECT_NE(message(d, o).find("stretch 0.5"), std::string::npos);
  d = PitDistribution{};
  o.coverage = 1.5;
  EXPECT_NE(message(d, o).find("coverage 1.5"), std::string::npos);
  // A coverage the pit budget cannot reach.
  d.radius = Range::fixed(1e-5);
  o.coverage = 0.9;
  o.maxCount = 1000;
  EXPECT_NE(message(d, o).find("needs more than 1000 pits"), std::string::npos);
  d.radius = {0.02, 0.01, false};
  o.coverage.reset();
  EXPECT_NE(message(d, o).find("reversed"), std::string::npos);
}

}  // namespace
