// Lloyd relaxation on the torus (cgal/periodic_lloyd.h, CGAL's
// Periodic_2_Delaunay_triangulation_2).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgal/periodic_lloyd.h"

namespace {

using render::TorusPoint;

std::vector<TorusPoint> uniformPoints(size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TorusPoint> p(n);
  for (auto& x : p) x = {u(rng), u(rng)};
  return p;
}

TEST(Lloyd, SpreadsPointsEvenly) {
  auto p = uniformPoints(1000, 1);
  const double before = render::normalisedNearestNeighbourDistance(p);
  // Uniform points: 0.5 / sqrt(N) against the hexagonal packing's 1.0746 / sqrt(N).
  EXPECT_NEAR(before, 0.465, 0.03);
  render::relaxPeriodicLloyd(p, 8);
  const double after = render::normalisedNearestNeighbourDistance(p);
  RecordProperty("nn_before", std::to_string(before));
  RecordProperty("nn_after", std::to_string(after));
  EXPECT_GT(after, 0.8);
  EXPECT_LT(after, 1.0);
  for (const auto& x : p) {
    ASSERT_GE(x[0], 0);
    ASSERT_LT(x[0], 1);
    ASSERT_GE(x[1], 0);
    ASSERT_LT(x[1], 1);
  }
}

TEST(Lloyd, IsDeterministic) {
  auto a = uniformPoints(300, 2), b = a;
  render::relaxPeriodicLloyd(a, 3);
  render::relaxPeriodicLloyd(b, 3);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i][0], b[i][0]);
    EXPECT_EQ(a[i][1], b[i][1]);
  }
}

// On the torus there is no border: relaxing a translated set gives the translated
// result. A relaxation on the square (cells clipped at its edges) would fail this.
TEST(Lloyd, CommutesWithTranslationsOfTheTorus) {
  auto a = uniformPoints(300, 3);
  std::vector<TorusPoint> b(a.size());
  const double tx = 0.37, ty = 0.61;
  for (size_t i = 0; i < a.size(); ++i)
    b[i] = {std::fmod(a[i][0] + tx, 1.0), std::fmod(a[i][1] + ty, 1.0)};
  render::relaxPeriodicLloyd(a, 3);
  render::relaxPeriodicLloyd(b, 3);
  for (size_t i = 0; i < a.size(); ++i) {
    double dx = std::abs(std::fmod(a[i][0] + tx, 1.0) - b[i][0]);
    double dy = std::abs(std::fmod(a[i][1] + ty, 1.0) - b[i][1]);
    dx = std::min(dx, 1 - dx);
    dy = std::min(dy, 1 - dy);
    EXPECT_LT(dx, 1e-9) << i;
    EXPECT_LT(dy, 1e-9) << i;
  }
}

TEST(Lloyd, FewAndDuplicatePointsAreHandled) {
  for (size_t n : {0u, 1u, 2u, 3u, 5u, 12u}) {
    auto p = uniformPoints(n, 4);
    render::relaxPeriodicLloyd(p, 3);
    for (const auto& x : p) {
      EXPECT_TRUE(x[0] >= 0 && x[0] < 1 && x[1] >= 0 && x[1] < 1) << n;
      EXPECT_TRUE(std::isfinite(x[0]) && std::isfinite(x[1]));
    }
  }
  auto p = uniformPoints(50, 5);
  p.push_back(p[7]);
  render::relaxPeriodicLloyd(p, 2);
  for (const auto& x : p) EXPECT_TRUE(x[0] >= 0 && x[0] < 1 && x[1] >= 0 && x[1] < 1);
}

}  // namespace
