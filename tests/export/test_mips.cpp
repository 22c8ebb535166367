// Mip chains filtered for normals (libscratch/mips.h, MATH.md section 10.5): sizes,
// unit length and consistent moments at every level, the held-out wrap test per level,
// and the widening of the lobe by what the mean normal lost.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scratch/mips.h"
#include "scratch_maps.h"

namespace {

using scratch::MipFilter;
using scratch::SurfaceMap;

// A periodic map of scratches with its moments.
SurfaceMap scratchedMap(int side, uint64_t seed = 3) {
  scratch::PitDistribution d;
  d.radius = {0.01, 0.05, true};
  d.depth = {0.2, 1, false};
  d.stretch = {1, 5, false};
  return export_test::surfaceOf(d, 60, seed, side);
}

// The map turned by (di, dj) whole texels: texel (i, j) of the result is texel
// (i - di, j - dj) of `m`, wrapping.
SurfaceMap shifted(const SurfaceMap& m, int di, int dj) {
  SurfaceMap s = m;
  for (int j = 0; j < m.height; ++j)
    for (int i = 0; i < m.width; ++i) {
      const int si = ((i - di) % m.width + m.width) % m.width;
      const int sj = ((j - dj) % m.height + m.height) % m.height;
      const size_t t = size_t(j * m.width + i), u = size_t(sj * m.width + si);
      for (size_t k = 0; k < 3; ++k) s.normal[3 * t + k] = m.normal[3 * u + k];
      for (size_t k = 0; k < 5 && !m.moments.empty(); ++k)
        s.moments[5 * t + k] = m.moments[5 * u + k];
    }
  return s;
}

TEST(Mips, LevelSizes) {
  EXPECT_EQ(scratch::mipLevelCount(4096, 4096), 13);
  EXPECT_EQ(scratch::mipLevelCount(5, 3), 3);
  EXPECT_EQ(scratch::mipLevelCount(1, 1), 1);
  SurfaceMap m;
  m.width = 5;
  m.height = 3;
  m.normal.assign(3 * 15, 0.0f);
  for (size_t t = 0; t < 15; ++t) m.normal[3 * t + 2] = 1;
  const auto levels = scratch::surfaceMips(m);
  ASSERT_EQ(levels.size(), 3u);
  EXPECT_EQ(levels[1].width, 2);
  EXPECT_EQ(levels[1].height, 1);
  EXPECT_EQ(levels[2].width, 1);
  EXPECT_EQ(levels[2].height, 1);
  EXPECT_TRUE(levels[2].moments.empty());
  // The tent filter halves even sides only, and says so.
  try {
    scratch::surfaceMips(m, {MipFilter::Tent});
    FAIL() << "an odd side was accepted by the tent filter";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("5×3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("box filter takes any size"), std::string::npos);
  }
}

TEST(Mips, UnitLengthAndConsistentMomentsAtEveryLevel) {
  const SurfaceMap base = scratchedMap(64);
  for (MipFilter f : {MipFilter::Box, MipFilter::Tent}) {
    const auto levels = scratch::surfaceMips(base, {f});
    ASSERT_EQ(levels.size(), 7u);
    for (size_t l = 0; l < levels.size(); ++l) {
      const SurfaceMap& m = levels[l];
      for (size_t t = 0; t < size_t(m.width * m.height); ++t) {
        const float* n = &m.normal[3 * t];
        ASSERT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1, 1e-6) << l << " " << t;
        ASSERT_GE(n[2], 0);
        const scratch::SlopeCovariance c = scratch::momentCovariance(&m.moments[5 * t]);
        // Positive semi-definite (the filter's weights are >= 0), up to float rounding.
        const double tol = 1e-5 * (1 + c.xx + c.yy);
        ASSERT_GE(c.xx * c.yy - c.xy * c.xy, -tol * (c.xx + c.yy)) << l << " " << t;
      }
    }
    if (f != MipFilter::Box) continue;
    // Box: level l is the plain mean of the base's 2^l × 2^l blocks.
    for (size_t l = 1; l < levels.size(); ++l) {
      const SurfaceMap& m = levels[l];
      const int k = 1 << l;
      double worst = 0;
      for (int j = 0; j < m.height; ++j)
        for (int i = 0; i < m.width; ++i)
          for (size_t c = 0; c < 5; ++c) {
            double s = 0;
            for (int b = 0; b < k; ++b)
              for (int a = 0; a < k; ++a)
                s += base.moments[5 * size_t((j * k + b) * base.width + i * k + a) + c];
            s /= double(k * k);
            const double got = m.moments[5 * size_t(j * m.width + i) + c];
            worst = std::max(worst, std::abs(got - s) / (1 + std::abs(s)));
          }
      EXPECT_LT(worst, 1e-5) << l;
    }
  }
}

TEST(Mips, EveryLevelIsSeamless) {
  // Held out: the level of a periodic map shifted by 2^L texels equals the level of the
  // map, shifted by 2^L / 2^l. A filter that clamps at the edges instead of wrapping
  // fails at the texels that the shift carries across them.
  const SurfaceMap base = scratchedMap(64, 11);
  const int di = 16, dj = 8;
  for (MipFilter f : {MipFilter::Box, MipFilter::Tent}) {
    const auto a = scratch::surfaceMips(base, {f});
    const auto b = scratch::surfaceMips(shifted(base, di, dj), {f});
    for (size_t l = 0; l <= 3; ++l) {
      const SurfaceMap expect = shifted(a[l], di >> l, dj >> l);
      double worst = 0;
      for (size_t k = 0; k < expect.normal.size(); ++k)
        worst = std::max(worst, double(std::abs(expect.normal[k] - b[l].normal[k])));
      for (size_t k = 0; k < expect.moments.size(); ++k)
        worst = std::max(worst, double(std::abs(expect.moments[k] - b[l].moments[k])) /
                                    (1 + std::abs(expect.moments[k])));
      EXPECT_LT(worst, 1e-6) << "filter " << int(f) << " level " << l;
    }
  }
}

TEST(Mips, WhatTheMeanNormalLosesWidensTheLobe) {
  // A parent's covariance is its children's mean covariance plus the spread of their
  // mean slopes (section 10.5): never narrower, and wider where the children's normals
  // disagree (where their mean is shorter than 1).
  const SurfaceMap base = scratchedMap(64, 5);
  const SurfaceMap up = scratch::downsample(base);
  int widened = 0, disagreeing = 0;
  for (int j = 0; j < up.height; ++j)
    for (int i = 0; i < up.width; ++i) {
      double childTrace = 0, nx = 0, ny = 0, nz = 0;
      for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
          const size_t t = size_t((2 * j + b) * base.width + 2 * i + a);
          const auto c = scratch::momentCovariance(&base.moments[5 * t]);
          childTrace += 0.25 * (c.xx + c.yy);
          nx += 0.25 * base.normal[3 * t];
          ny += 0.25 * base.normal[3 * t + 1];
          nz += 0.25 * base.normal[3 * t + 2];
        }
      const auto c = scratch::momentCovariance(&up.moments[5 * size_t(j * up.width + i)]);
      const double trace = c.xx + c.yy;
      ASSERT_GE(trace, childTrace - 1e-5 * (1 + childTrace)) << i << " " << j;
      if (1 - std::sqrt(nx * nx + ny * ny + nz * nz) > 1e-3) {
        ++disagreeing;
        if (trace > childTrace * (1 + 1e-3) + 1e-6) ++widened;
      }
    }
  ASSERT_GT(disagreeing, 20);
  EXPECT_EQ(widened, disagreeing);
}

}  // namespace
