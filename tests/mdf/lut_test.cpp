// The square-to-disk map of disk.h (MATH.md section 1) and the lookup tables of lut.h:
// layout v1, tabulation, the interpolated lookup, and independence of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <vector>

#include <tbb/task_arena.h>

#include "mdf/batch.h"
#include "mdf/disk.h"
#include "mdf/lut.h"
#include "test_support.h"

namespace {

using mdf::LutContent;
using mdf::LutImage;
using mdf::LutLayout;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;

// --- concentric / inverseConcentric ---------------------------------------------------------

template <class T>
class Concentric : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Concentric, Precisions);

TYPED_TEST(Concentric, RoundTripsBothWays) {
  using T = TypeParam;
  const double eps = std::numeric_limits<T>::epsilon();
  mdftest::Rng rng(41);
  std::vector<Vec2<double>> squares;
  const int n = 64;  // a grid with the edges, the axes and the diagonals on it
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) squares.emplace_back(double(i) / n, double(j) / n);
  for (int k = 0; k < 20000; ++k) squares.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1));
  double worstSquare = 0, worstDisk = 0;
  for (Vec2<double> s : squares) {
    const Vec2<T> st = mdftest::toPrecision<T>(s);
    const Vec2<T> p = mdf::concentric(st.x, st.y);
    const double r = glm::length(mdftest::toDouble(p));
    ASSERT_LE(r, 1 + 2 * eps);
    // The boundary of the square is the circle.
    if (std::max(std::abs(st.x), std::abs(st.y)) == T(1)) {
      EXPECT_NEAR(r, 1.0, 2 * eps);
    }
    const Vec2<T> back = mdf::inverseConcentric(p);
    const double e = glm::length(mdftest::toDouble(back) - mdftest::toDouble(st));
    worstSquare = std::max(worstSquare, e);
    EXPECT_LE(e, 8 * eps) << "(a, b) = (" << st.x << ", " << st.y << ")";
  }
  for (int k = 0; k < 20000; ++k) {
    const Vec2<T> p = mdftest::toPrecision<T>(rng.disk());
    const double e = glm::length(mdftest::toDouble(mdf::concentric(mdf::inverseConcentric(p).x,
                                                                   mdf::inverseConcentric(p).y)) -
                                 mdftest::toDouble(p));
    worstDisk = std::max(worstDisk, e);
    EXPECT_LE(e, 8 * eps);
  }
  EXPECT_EQ(mdf::concentric(T(0), T(0)), Vec2<T>(0, 0));
  EXPECT_EQ(mdf::inverseConcentric(Vec2<T>(0, 0)), Vec2<T>(0, 0));
  std::cout << "measured: concentric round trip, square " << worstSquare << ", disk " << worstDisk
            << "\n";
}

// pbrt's formulas of MATH.md section 1 at points worked by hand, and area preservation:
// the Jacobian determinant of concentric() is π/4 everywhere off the seams.
TEST(Concentric, MatchesTheFormulaAndPreservesArea) {
  auto expectNear = [](Vec2<double> a, Vec2<double> b) {
    EXPECT_NEAR(a.x, b.x, 1e-15);
    EXPECT_NEAR(a.y, b.y, 1e-15);
  };
  // |a| > |b|: r = a, φ = (π/4)(b/a).
  expectNear(mdf::concentric(0.5, 0.25), 0.5 * Vec2<double>(std::cos(kPi / 8), std::sin(kPi / 8)));
  expectNear(mdf::concentric(-1.0, 0.0), Vec2<double>(-1, 0));
  // otherwise: r = b, φ = π/2 - (π/4)(a/b).
  expectNear(mdf::concentric(0.25, 0.5),
             0.5 * Vec2<double>(std::cos(3 * kPi / 8), std::sin(3 * kPi / 8)));
  expectNear(mdf::concentric(1.0, 1.0), Vec2<double>(std::sqrt(0.5), std::sqrt(0.5)));
  expectNear(mdf::concentric(0.0, -0.5), Vec2<double>(0, -0.5));
  mdftest::Rng rng(42);
  for (int k = 0; k < 2000; ++k) {
    const double a = rng.uniform(-0.99, 0.99), b = rng.uniform(-0.99, 0.99);
    if (std::abs(std::abs(a) - std::abs(b)) < 1e-3 || std::abs(a) < 1e-3 || std::abs(b) < 1e-3)
      continue;  // the seams, where the map is not differentiable
    const double h = 1e-6;
    const Vec2<double> da = (mdf::concentric(a + h, b) - mdf::concentric(a - h, b)) / (2 * h);
    const Vec2<double> db = (mdf::concentric(a, b + h) - mdf::concentric(a, b - h)) / (2 * h);
    EXPECT_NEAR(da.x * db.y - da.y * db.x, kPi / 4, 1e-7);
  }
}

// --- Layout v1 -------------------------------------------------------------------------------

// Tile (i, j) holds Δ = concentric(2(i+0.5)/M - 1, 1 - 2(j+0.5)/M), texel (a, b) the point
// q = concentric(2(a+0.5)/N - 1, 1 - 2(b+0.5)/N): row 0 at the top (v = +1).
TEST(LutLayout, NodesFollowLayoutV1) {
  const LutLayout layout{5, 7};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      EXPECT_EQ(mdf::lutDelta(layout, i, j),
                mdf::concentric(2 * (i + 0.5) / 5 - 1, 1 - 2 * (j + 0.5) / 5));
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b)
      EXPECT_EQ(mdf::lutPoint(layout, a, b),
                mdf::concentric(2 * (a + 0.5) / 7 - 1, 1 - 2 * (b + 0.5) / 7));
  EXPECT_GT(mdf::lutPoint(layout, 3, 0).y, 0);  // row 0 is the top of the disk
  EXPECT_LT(mdf::lutPoint(layout, 3, 6).y, 0);
  EXPECT_EQ(layout.side(), 35);
  EXPECT_EQ(layout.texels(), 35 * 35);
}

// Every texel of a tabulated table is the variant evaluated in double at its node by
// deformedMdfBatch (batch.h; robustness_test.cpp holds it to deformedMdf), then rounded
// to float; column X = i·N + a, row Y = j·N + b. A point's batch value does not depend
// on the batch, so the node is evaluated alone here.
TEST(LutTabulate, StoresTheVariantAtEveryNode) {
  const LutLayout layout{4, 6};
  const mdf::Lobe<double> lobe{300, 40};
  for (Variant v : mdf::kAllVariants) {
    const LutImage lut = mdf::tabulate(LutContent::Mdf, v, lobe, layout);
    ASSERT_EQ(lut.channels, 1);
    ASSERT_EQ(lut.pixels.size(), size_t(layout.texels()));
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const mdf::Tilt<double> tilt = mdf::Tilt<double>::fromDelta(mdf::lutDelta(layout, i, j));
        for (int b = 0; b < 6; ++b)
          for (int a = 0; a < 6; ++a) {
            const Vec3<double> h = mdf::diskToHemisphere(mdf::lutPoint(layout, a, b));
            double value = 0;
            mdf::deformedMdfBatch(v, lobe, {&tilt, 1}, {&h, 1}, {&value, 1});
            const float expected = float(value);
            ASSERT_EQ(lut.at(i * 6 + a, j * 6 + b), expected)
                << mdf::variantName(v) << " tile (" << i << "," << j << ") texel (" << a << "," << b
                << ")";
          }
      }
  }
  const LutImage warp = mdf::tabulate(LutContent::Warp, Variant::Mdf, lobe, layout);
  ASSERT_EQ(warp.channels, 3);
  ASSERT_EQ(warp.pixels.size(), size_t(layout.texels()) * 3);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const mdf::Tilt<double> tilt = mdf::Tilt<double>::fromDelta(mdf::lutDelta(layout, i, j));
      for (int b = 0; b < 6; ++b)
        for (int a = 0; a < 6; ++a) {
          const Vec2<double> q = mdf::lutPoint(layout, a, b);
          const mdf::RadialPreimage<double> pre = mdf::inverseRadialWarp(q, tilt);
          const int64_t x = i * 6 + a, y = j * 6 + b;
          EXPECT_EQ(warp.at(x, y, 0), float(pre.p.x));
          EXPECT_EQ(warp.at(x, y, 1), float(pre.p.y));
          EXPECT_EQ(warp.at(x, y, 2), float(mdf::radialJacobianFactor(pre)));
        }
    }
}

// --- Lookup ---------------------------------------------------------------------------------

// Continuous coordinates of layout v1, computed here from MATH.md section 1 (not lut.cpp):
// texel centres at integers, clamped to [0, res - 1].
double texelCoordinate(double s, int res, bool flip) {
  const double f = (flip ? (1 - s) : (s + 1)) * 0.5 * res - 0.5;
  return std::clamp(f, 0.0, double(res - 1));
}

TEST(LutLookup, ReproducesNodesAtTexelAndTileCentres) {
  const LutLayout layout{6, 10};
  const LutImage lut = mdf::tabulate(LutContent::Mdf, Variant::MdfJacobian, {500, 20}, layout);
  double worst = 0;
  int exact = 0, total = 0;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i)
      for (int b = 0; b < 10; ++b)
        for (int a = 0; a < 10; ++a) {
          const float node = lut.at(i * 10 + a, j * 10 + b);
          const float got =
              mdf::lookupLut(lut, mdf::lutPoint(layout, a, b), mdf::lutDelta(layout, i, j));
          // The node's coordinates come back through inverseConcentric a few ulps off the
          // integer, so the neighbours (texels and tiles) get weights of ~N·eps = 1e-15: the
          // value is the node to float precision plus 1e-13 of the largest neighbour (which
          // matters only for nodes 1e7 times smaller than it, at the edge of a narrow lobe).
          float neighbourMax = node;
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di)
              for (int db = -1; db <= 1; ++db)
                for (int da = -1; da <= 1; ++da) {
                  const int ti = std::clamp(i + di, 0, 5), tj = std::clamp(j + dj, 0, 5);
                  const int x = std::clamp(a + da, 0, 9), y = std::clamp(b + db, 0, 9);
                  neighbourMax = std::max(neighbourMax, lut.at(ti * 10 + x, tj * 10 + y));
                }
          const double err = std::abs(double(got) - double(node));
          worst = std::max(worst, err / double(neighbourMax));
          EXPECT_LE(err, 1e-6 * double(node) + 1e-13 * double(neighbourMax))
              << "tile (" << i << "," << j << ") texel (" << a << "," << b << ")";
          exact += got == node;
          ++total;
        }
  std::cout << "measured: lookup at nodes: " << exact << " of " << total
            << " bitwise equal, worst error relative to the largest neighbour " << worst << "\n";
}

// A table holding A + B·a + C·b + D·i + E·j (affine in the texel and in the tile indices):
// the lookup must return that function of the continuous coordinates, clamped to the
// centres at the borders. This pins down the weights and the orientation of both levels.
TEST(LutLookup, InterpolatesBilinearlyWithinAndAcrossTiles) {
  const int m = 5, n = 8;
  LutImage lut{LutLayout{m, n}, LutContent::Mdf, 1, {}};
  lut.pixels.resize(size_t(lut.layout.texels()));
  auto f = [](double a, double b, double i, double j) {
    return 1.0 + 0.25 * a - 0.125 * b + 2.0 * i + 0.5 * j;
  };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a)
          lut.pixels[size_t((j * n + b) * lut.layout.side() + i * n + a)] = float(f(a, b, i, j));
  mdftest::Rng rng(43);
  for (int k = 0; k < 5000; ++k) {
    const Vec2<double> q = rng.disk(), delta = rng.disk(0.999);
    const Vec2<double> sq = mdf::inverseConcentric(q), sd = mdf::inverseConcentric(delta);
    const double expected = f(texelCoordinate(sq.x, n, false), texelCoordinate(sq.y, n, true),
                              texelCoordinate(sd.x, m, false), texelCoordinate(sd.y, m, true));
    EXPECT_NEAR(mdf::lookupLut(lut, q, delta), expected, 1e-5 * expected)
        << "q=(" << q.x << "," << q.y << ") Δ=(" << delta.x << "," << delta.y << ")";
  }
}

// Elsewhere the lookup lies between the 16 nodes it interpolates (2 × 2 texels in each of
// the 2 × 2 tiles around Δ), here found from MATH.md's layout, not from lut.cpp.
TEST(LutLookup, LiesBetweenTheNeighbouringNodes) {
  const LutLayout layout{8, 12};
  for (Variant v : {Variant::Mdf, Variant::Mobius, Variant::Nmap}) {
    const LutImage lut = mdf::tabulate(LutContent::Mdf, v, {80, 15}, layout);
    mdftest::Rng rng(44);
    for (int k = 0; k < 4000; ++k) {
      const Vec2<double> q = rng.disk(), delta = rng.disk(0.999);
      const Vec2<double> sq = mdf::inverseConcentric(q), sd = mdf::inverseConcentric(delta);
      const double fa = texelCoordinate(sq.x, 12, false), fb = texelCoordinate(sq.y, 12, true);
      const double fi = texelCoordinate(sd.x, 8, false), fj = texelCoordinate(sd.y, 8, true);
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int tj : {int(fj), std::min(int(fj) + 1, 7)})
        for (int ti : {int(fi), std::min(int(fi) + 1, 7)})
          for (int b : {int(fb), std::min(int(fb) + 1, 11)})
            for (int a : {int(fa), std::min(int(fa) + 1, 11)}) {
              lo = std::min(lo, lut.at(ti * 12 + a, tj * 12 + b));
              hi = std::max(hi, lut.at(ti * 12 + a, tj * 12 + b));
            }
      const float got = mdf::lookupLut(lut, q, delta);
      EXPECT_GE(got, lo * (1 - 1e-6f)) << mdf::variantName(v);
      EXPECT_LE(got, hi * (1 + 1e-6f)) << mdf::variantName(v);
    }
  }
}

// --- Tabulation: threads, progress, cancellation ---------------------------------------------

TEST(LutTabulate, DoesNotDependOnTheThreadCount) {
  const LutLayout layout{24, 16};
  for (LutContent content : {LutContent::Mdf, LutContent::Warp}) {
    LutImage one;
    tbb::task_arena single(1);
    single.execute([&] { one = mdf::tabulate(content, Variant::MdfJacobian, {1000, 30}, layout); });
    const LutImage all = mdf::tabulate(content, Variant::MdfJacobian, {1000, 30}, layout);
    ASSERT_EQ(one.pixels.size(), all.pixels.size());
    ASSERT_FALSE(one.pixels.empty());
    EXPECT_EQ(std::memcmp(one.pixels.data(), all.pixels.data(), one.pixels.size() * sizeof(float)),
              0)
        << "content " << mdf::lutContentName(content);
  }
  std::cout << "threads available to the default arena: " << tbb::this_task_arena::max_concurrency()
            << "\n";
}

TEST(LutTabulate, ReportsProgressAndCancels) {
  const LutLayout layout{6, 4};
  std::atomic<int> calls{0};
  std::atomic<bool> sawEnd{false}, outOfRange{false};
  mdf::TabulateOptions options;
  options.progress = [&](double done) {
    ++calls;
    if (!(done > 0 && done <= 1)) outOfRange = true;
    if (done == 1) sawEnd = true;
    return true;
  };
  const LutImage full = mdf::tabulate(LutContent::Mdf, Variant::Mdf, {50, 50}, layout, options);
  EXPECT_EQ(calls.load(), 36);  // once per tile
  EXPECT_TRUE(sawEnd.load());
  EXPECT_FALSE(outOfRange.load());
  EXPECT_EQ(full.pixels.size(), size_t(layout.texels()));

  options.progress = [](double) { return false; };
  const LutImage cancelled =
      mdf::tabulate(LutContent::Mdf, Variant::Mdf, {50, 50}, layout, options);
  EXPECT_TRUE(cancelled.pixels.empty());
}

}  // namespace
