// Rasterisation (libscratch/raster.h): texels against the closed form, height against
// normal, agreement of the maps, anti-aliasing, determinism across thread counts, seams,
// and extreme inputs.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "pit_helper.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

namespace {

using scratch::Pit;
using scratch::PitField;
using scratch::RasterMaps;
using scratch::RasterOptions;

using testing_scratch::pit;

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

RasterOptions options(int side, int samples, bool centred = true) {
  RasterOptions o;
  o.width = o.height = side;
  o.samples = samples;
  o.centred = centred;
  o.wantHeight = o.wantIds = o.wantCoverage = o.wantMoments = true;
  o.normalLength =
      scratch::NormalLength::Mean;  // these tests hold the mean against its sub-samples
  return o;
}

// Texture-space position of sub-sample (a, b) of texel (i, j), centred strata.
scratch::Vec2 samplePosition(int i, int j, int a, int b, int side, int n) {
  return {(i + (a + 0.5) / n) / side, 1 - (j + (b + 0.5) / n) / side};
}

PitField mixedField(uint64_t seed, uint64_t count, double rLo, double rHi) {
  scratch::PitDistribution d;
  d.radius = {rLo, rHi, true};
  d.depth = {0.2, 1, false};
  d.stretch = {1, 6, false};
  scratch::GenerateOptions g;
  g.count = count;
  g.seed = seed;
  return PitField(scratch::generatePits(d, g));
}

void expectValid(const RasterMaps& m) {
  const size_t texels = size_t(m.width) * size_t(m.rows);
  for (size_t t = 0; t < texels; ++t) {
    const float x = m.normal[3 * t], y = m.normal[3 * t + 1], z = m.normal[3 * t + 2];
    ASSERT_TRUE(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) << t;
    ASSERT_LE(x * x + y * y + z * z, 1 + 1e-5) << t;
    ASSERT_GE(z, 0) << t;
    if (!m.height.empty()) {
      ASSERT_TRUE(std::isfinite(m.height[t]) && m.height[t] <= 0) << t;
    }
    for (size_t c = 0; c < (m.moments.empty() ? 0 : 5); ++c) {
      ASSERT_TRUE(std::isfinite(m.moments[5 * t + c]));
    }
  }
}

TEST(Raster, HemisphereTexelsMatchTheClosedForm) {
  const double r = 0.2;
  const PitField field({pit(0.5, 0.5, r)});
  for (const int n : {1, 4}) {
    const int side = 128;
    const RasterMaps m = scratch::rasterize(field, options(side, n));
    double worst = 0;
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        // The mean of the closed form over the texel's sub-samples.
        double sx = 0, sy = 0, sz = 0, sh = 0;
        for (int b = 0; b < n; ++b)
          for (int a = 0; a < n; ++a) {
            const scratch::Vec2 x = samplePosition(i, j, a, b, side, n);
            const double qx = (x.x - 0.5) / r, qy = (x.y - 0.5) / r, q2 = qx * qx + qy * qy;
            if (q2 < 1) {
              sx -= qx;
              sy -= qy;
              sz += std::sqrt(1 - q2);
              sh -= r * std::sqrt(1 - q2);
            } else {
              sz += 1;
            }
          }
        const size_t t = size_t(j * side + i);
        const double k = 1.0 / (n * n);
        worst = std::max({worst, std::abs(m.normal[3 * t] - sx * k),
                          std::abs(m.normal[3 * t + 1] - sy * k),
                          std::abs(m.normal[3 * t + 2] - sz * k)});
        EXPECT_NEAR(m.height[t], sh * k, 2e-7);
      }
    // Float evaluation: about 1e-7 of a unit normal (3e-8 and 9e-8 measured); more only
    // within ~1e-6 of the rim, where z = sqrt(1 - |q|²) amplifies the rounding of |q|²,
    // which this grid of sub-samples does not come near.
    RecordProperty("worst_normal_error_n" + std::to_string(n), sci(worst));
    EXPECT_LT(worst, 1e-6) << n;
  }
}

TEST(Raster, SingleSampleTexelsAreTheAnalyticSampleOfTheirPit) {
  const PitField field = mixedField(1, 300, 0.01, 0.08);
  const int side = 256;
  const RasterMaps m = scratch::rasterize(field, options(side, 1));
  int carved = 0, mismatched = 0;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const size_t t = size_t(j * side + i);
      const scratch::Vec2 x = samplePosition(i, j, 0, 0, side, 1);
      const scratch::FieldSample f = field.at(x);
      if (m.ids[t] == 0) {
        EXPECT_EQ(f.id, -1);
        continue;
      }
      ++carved;
      if (int64_t(m.ids[t]) - 1 != f.id) {
        ++mismatched;  // a near-tie of two pits, decided in float here and double there
        continue;
      }
      EXPECT_NEAR(m.normal[3 * t], f.normal.x, 1e-4);
      EXPECT_NEAR(m.normal[3 * t + 1], f.normal.y, 1e-4);
      EXPECT_NEAR(m.normal[3 * t + 2], f.normal.z, 1e-4);
      // H = -d r z in float: z = sqrt(1 - |q|²) turns the ~3e-7 rounding of |q|² into
      // 1.5e-7 / z (stated tolerance: d r (1e-6 + 3e-7 / z)).
      const scratch::Pit& p = field.pits()[size_t(f.id)];
      const double dr = p.depth * p.radius, z = -f.height / dr;
      EXPECT_NEAR(m.height[t], f.height, dr * (1e-6 + 3e-7 / std::max(z, 1e-6)));
      EXPECT_EQ(m.coverage[t], 1.0f);
    }
  EXPECT_GT(carved, side * side / 4);
  EXPECT_LE(mismatched, carved / 1000);
}

TEST(Raster, HeightAndNormalAgree) {
  // Normal = normalize(-∇H) with ∇H from central differences of the height map.
  const double r = 0.3;
  const PitField field({pit(0.5, 0.5, r, 0.6, 0.4, 1.5)});
  const int side = 1024;
  const RasterMaps m = scratch::rasterize(field, options(side, 1));
  const double h = 1.0 / side;
  double worst = 0;
  int checked = 0;
  for (int j = 1; j + 1 < side; ++j)
    for (int i = 1; i + 1 < side; ++i) {
      const scratch::Vec2 x = samplePosition(i, j, 0, 0, side, 1);
      const scratch::Vec2 q = field.shapes()[0].q({x.x - 0.5, x.y - 0.5});
      if (q.x * q.x + q.y * q.y > 0.81) continue;  // |q| < 0.9: away from the steep rim
      auto H = [&](int a, int b) { return double(m.height[size_t(b * side + a)]); };
      const double gx = (H(i + 1, j) - H(i - 1, j)) / (2 * h);
      const double gy = (H(i, j - 1) - H(i, j + 1)) / (2 * h);  // row j - 1 is +v
      const double n = std::sqrt(gx * gx + gy * gy + 1);
      const size_t t = size_t(j * side + i);
      worst =
          std::max({worst, std::abs(m.normal[3 * t] + gx / n),
                    std::abs(m.normal[3 * t + 1] + gy / n), std::abs(m.normal[3 * t + 2] - 1 / n)});
      ++checked;
    }
  EXPECT_GT(checked, 100000);
  RecordProperty("worst_fd_error", sci(worst));
  // Stated tolerance: 5e-4 (central differences over one texel, h²·H''' near |q| = 0.9,
  // plus float heights differenced over 1e-3; 5.4e-5 measured).
  EXPECT_LT(worst, 5e-4);
}

TEST(Raster, MapsAgreeAtEveryTexel) {
  const PitField field = mixedField(2, 2000, 0.002, 0.03);
  const RasterMaps m = scratch::rasterize(field, options(300, 4, false));
  expectValid(m);
  const size_t texels = 300 * 300;
  int partial = 0;
  for (size_t t = 0; t < texels; ++t) {
    if (m.ids[t] == 0) {
      // Nothing carved: exactly flat everywhere.
      ASSERT_EQ(m.coverage[t], 0.0f);
      ASSERT_EQ(m.height[t], 0.0f);
      ASSERT_EQ(m.normal[3 * t], 0.0f);
      ASSERT_EQ(m.normal[3 * t + 1], 0.0f);
      ASSERT_EQ(m.normal[3 * t + 2], 1.0f);
      for (int c = 0; c < 5; ++c) ASSERT_EQ(m.moments[5 * t + size_t(c)], 0.0f);
    } else {
      ASSERT_LE(m.ids[t], field.size());
      ASSERT_GT(m.coverage[t], 0.0f);
      ASSERT_LE(m.height[t], 0.0f);
      partial += m.coverage[t] < 1;
      // The second moments bound the squared means (a variance is not negative).
      const float* s = &m.moments[5 * t];
      ASSERT_GE(s[2] - s[0] * s[0], -1e-3f * (1 + s[2]));
      ASSERT_GE(s[3] - s[1] * s[1], -1e-3f * (1 + s[3]));
    }
  }
  EXPECT_GT(partial, 1000);
}

TEST(Raster, AveragedNormalKeepsItsLength) {
  // A texel straddling a pit's rim averages normals that disagree: |n̄| < 1, and the
  // length is kept (not renormalised).
  const PitField field({pit(0.5, 0.5, 0.25)});
  const RasterMaps m = scratch::rasterize(field, options(64, 8));
  float shortest = 1;
  for (size_t t = 0; t < 64 * 64; ++t) {
    const float* n = &m.normal[3 * t];
    shortest = std::min(shortest, std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
  }
  EXPECT_LT(shortest, 0.9f);
  // A texel near the centre, where the normal turns slowly, is nearly unit.
  const float* c = &m.normal[3 * (32 * 64 + 32)];
  EXPECT_GT(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), 0.999f);
}

TEST(Raster, MomentsAreSlopesAtOneSample) {
  const PitField field({pit(0.5, 0.5, 0.3, 0.5, 0.2, 1.4)});
  const RasterMaps m = scratch::rasterize(field, options(64, 1));
  for (size_t t = 0; t < 64 * 64; ++t) {
    if (m.ids[t] == 0) continue;
    const float* n = &m.normal[3 * t];
    const float* s = &m.moments[5 * t];
    if (n[2] < 0.05f) continue;  // near the rim the slope is limited
    EXPECT_NEAR(s[0], n[0] / n[2], 1e-3 * (1 + std::abs(s[0])));
    EXPECT_NEAR(s[1], n[1] / n[2], 1e-3 * (1 + std::abs(s[1])));
    EXPECT_NEAR(s[2], s[0] * s[0], 1e-3 * (1 + s[2]));
    EXPECT_NEAR(s[4], s[0] * s[1], 1e-3 * (1 + std::abs(s[4])));
  }
}

TEST(Raster, CornerPitShowsInAllFourCornersOfTheMap) {
  const PitField field({pit(0, 0, 0.1)});
  const int side = 100;
  const RasterMaps m = scratch::rasterize(field, options(side, 2));
  auto at = [&](int i, int j) { return &m.normal[3 * size_t(j * side + i)]; };
  for (int k : {0, 3, 5}) {
    // Texel (k, k) from each corner; v = 0 is the bottom row.
    const float* bl = at(k, side - 1 - k);
    const float* br = at(side - 1 - k, side - 1 - k);
    const float* tl = at(k, k);
    const float* tr = at(side - 1 - k, k);
    EXPECT_EQ(m.ids[size_t((side - 1 - k) * side + k)], 1u);
    EXPECT_EQ(m.ids[size_t(k * side + side - 1 - k)], 1u);
    EXPECT_LT(bl[0], 0);  // right of the centre: normal towards -u
    EXPECT_LT(bl[1], 0);  // above it: towards -v
    EXPECT_NEAR(br[0], -bl[0], 1e-5);
    EXPECT_NEAR(br[1], bl[1], 1e-5);
    EXPECT_NEAR(tl[0], bl[0], 1e-5);
    EXPECT_NEAR(tl[1], -bl[1], 1e-5);
    EXPECT_NEAR(tr[0], -bl[0], 1e-5);
    EXPECT_NEAR(tr[1], -bl[1], 1e-5);
  }
  EXPECT_EQ(m.ids[size_t(50 * side + 50)], 0u);
}

TEST(Raster, IdenticalWhateverTheThreadCount) {
  const PitField field = mixedField(5, 3000, 0.002, 0.02);
  RasterOptions o = options(333, 3, false);  // not a multiple of the tile size
  RasterMaps one, two;
  tbb::task_arena(1).execute([&] { one = scratch::rasterize(field, o); });
  tbb::task_arena(2).execute([&] { two = scratch::rasterize(field, o); });
  EXPECT_TRUE(one.normal == two.normal);
  EXPECT_TRUE(one.height == two.height);
  EXPECT_TRUE(one.ids == two.ids);
  EXPECT_TRUE(one.coverage == two.coverage);
  EXPECT_TRUE(one.moments == two.moments);
}

TEST(Raster, BandsConcatenateToTheWholeMap) {
  const PitField field = mixedField(9, 2000, 0.002, 0.03);
  const RasterOptions o = options(250, 4, false);
  const RasterMaps whole = scratch::rasterize(field, o);
  scratch::BandRasterizer bands(field, o);
  ASSERT_EQ(bands.bandRows(), 16);
  std::vector<float> normal, moments;
  std::vector<uint32_t> ids;
  for (int y = 0; y < 250; y += 3 * bands.bandRows()) {
    const RasterMaps b = bands.rows(y, std::min(250, y + 3 * bands.bandRows()));
    normal.insert(normal.end(), b.normal.begin(), b.normal.end());
    moments.insert(moments.end(), b.moments.begin(), b.moments.end());
    ids.insert(ids.end(), b.ids.begin(), b.ids.end());
  }
  EXPECT_TRUE(normal == whole.normal);
  EXPECT_TRUE(moments == whole.moments);
  EXPECT_TRUE(ids == whole.ids);
  EXPECT_THROW(bands.rows(5, 16), std::invalid_argument);  // not on a tile row
}

// Mean |Δn| between columns c and c + 1 of a (possibly tiled) normal map.
double columnStep(const std::vector<float>& n, int w, int h, int c) {
  double s = 0;
  for (int j = 0; j < h; ++j)
    for (int k = 0; k < 3; ++k)
      s += std::abs(n[3 * size_t(j * w + (c + 1) % w) + size_t(k)] -
                    n[3 * size_t(j * w + c) + size_t(k)]);
  return s / h;
}

// z-score of the seam step against the interior column steps.
double seamScore(const std::vector<float>& n, int w, int h) {
  double sum = 0, sum2 = 0;
  for (int c = 0; c + 1 < w; ++c) {
    const double s = columnStep(n, w, h, c);
    sum += s;
    sum2 += s * s;
  }
  const double mean = sum / (w - 1), sd = std::sqrt(std::max(sum2 / (w - 1) - mean * mean, 1e-30));
  return (columnStep(n, w, h, w - 1) - mean) / sd;
}

TEST(Raster, NoSeamAcrossTheTileEdge) {
  const PitField field = mixedField(6, 1500, 0.003, 0.03);
  const int side = 256;
  const RasterMaps m = scratch::rasterize(field, options(side, 4, false));
  // Columns (the u seam) and, transposed, rows (the v seam).
  std::vector<float> t(m.normal.size());
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i)
      for (int k = 0; k < 3; ++k)
        t[3 * size_t(i * side + j) + size_t(k)] = m.normal[3 * size_t(j * side + i) + size_t(k)];
  const double zu = seamScore(m.normal, side, side), zv = seamScore(t, side, side);
  RecordProperty("seam_z_u", std::to_string(zu));
  RecordProperty("seam_z_v", std::to_string(zv));
  EXPECT_LT(zu, 3);
  EXPECT_LT(zv, 3);
  // The statistic sees a seam when there is one: the same map cut in the middle.
  std::vector<float> cut(m.normal.size());
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i)
      for (int k = 0; k < 3; ++k)
        cut[3 * size_t(j * side + i) + size_t(k)] =
            m.normal[3 * size_t(j * side + (i < side / 2 ? i : i + 17) % side) + size_t(k)];
  std::vector<float> shifted(cut.size());  // put the cut's seam at the tile edge
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i)
      for (int k = 0; k < 3; ++k)
        shifted[3 * size_t(j * side + i) + size_t(k)] =
            cut[3 * size_t(j * side + (i + side / 2) % side) + size_t(k)];
  const double zcut = seamScore(shifted, side, side);
  RecordProperty("seam_z_control", std::to_string(zcut));
  EXPECT_GT(zcut, 3);
}

TEST(Raster, ExtremeInputsGiveValidMaps) {
  // Radius far below a texel (1/256 of one), a million pits, stretch 100, depth near 0.
  {
    const PitField field({pit(0.3, 0.3, 1e-5), pit(0.7, 0.2, 1e-9, 1, 0.3, 50)});
    const RasterMaps m = scratch::rasterize(field, options(256, 4, false));
    expectValid(m);
  }
  {
    const PitField field = mixedField(7, 1'000'000, 1e-5, 4e-4);
    RasterOptions o = options(512, 2, false);
    const RasterMaps m = scratch::rasterize(field, o);
    expectValid(m);
    double carved = 0;
    for (float c : m.coverage) carved += c;
    EXPECT_GT(carved / (512.0 * 512.0), 0.05);
  }
  {
    const PitField field(
        {pit(0.5, 0.5, 0.004, 1, 0.25, 100), pit(0.2, 0.8, 0.0049, 1e-7, 1.3, 100)});
    const RasterMaps m = scratch::rasterize(field, options(512, 4, false));
    expectValid(m);
    int carved = 0;
    for (uint32_t id : m.ids) carved += id != 0;
    EXPECT_GT(carved, 500);  // two scratches 0.8 and 1 tile long
  }
  {
    const PitField field({pit(0.5, 0.5, 0.3, 1e-9)});
    const RasterMaps m = scratch::rasterize(field, options(128, 4, false));
    expectValid(m);
    // Nearly flat inside; the rim's normal still leans (the profile is vertical there).
    const float* c = &m.normal[3 * (64 * 128 + 64)];
    EXPECT_GT(c[2], 0.999999f);
  }
}

TEST(Raster, RefusesBadOptions) {
  const PitField field({pit(0.5, 0.5, 0.1)});
  RasterOptions o = options(0, 4);
  EXPECT_THROW(scratch::rasterize(field, o), std::invalid_argument);
  o = options(16, 17);
  EXPECT_THROW(scratch::rasterize(field, o), std::invalid_argument);
}

TEST(Raster, ProgressCancels) {
  const PitField field = mixedField(8, 100, 0.01, 0.02);
  RasterOptions o = options(512, 2);
  o.progress = [](double f) { return f < 0.1; };
  const RasterMaps m = scratch::rasterize(field, o);
  EXPECT_TRUE(m.cancelled);
  EXPECT_TRUE(m.normal.empty());
}

}  // namespace
