// The ambient occlusion of a periodic height field (render/occlusion.h, MATH.md section
// 10.9), from horizons (the default) and from rays: a flat map gives 1 everywhere, a tilted
// normal on it the sky's share of its lobe, the centre and every wall point of a
// hemispherical pit their closed form (1/2), a pit across the tile's corner the same
// occlusion as that pit in the middle (seamless), the horizons the rays' answer on a pits
// map, the same bytes for any thread count, and the mips the means of their footprints.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "oiio/fourier.h"
#include "reference/occlusion.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

namespace {

// A hemispherical pit of radius r (tile units) centred at (cx, cy) on an n x n tile,
// wrapped, row 0 at the top; its unit normals (towards the sphere's centre), OpenGL (+v up,
// along the rows' -y).
struct Field {
  int n = 0, m = 0;  // width, height (m: n where 0)
  std::vector<float> height, normal;
};
Field hemisphere(int n, double r, double cx, double cy) {
  Field f;
  f.n = n;
  f.height.assign(size_t(n) * n, 0);
  f.normal.assign(3 * size_t(n) * n, 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double dx = (x + 0.5) / n - cx, dy = (y + 0.5) / n - cy;
      dx -= std::round(dx);
      dy -= std::round(dy);
      const double d2 = dx * dx + dy * dy;
      const size_t t = size_t(y) * n + x;
      float* nn = &f.normal[3 * t];
      nn[2] = 1;
      if (d2 < r * r) {
        const double z = std::sqrt(r * r - d2);
        f.height[t] = float(-z);
        nn[0] = float(-dx / r);
        nn[1] = float(dy / r);
        nn[2] = float(z / r);
      }
    }
  return f;
}

using render::OcclusionTracer;

std::vector<float> occlusionOf(const Field& f, int rays,
                               OcclusionTracer tracer = OcclusionTracer::Horizon,
                               double reach = 0.25) {
  render::OcclusionInput in;
  in.tracer = tracer;
  in.reach = reach;
  in.width = f.n;
  in.height = f.m > 0 ? f.m : f.n;
  in.heights = f.height.data();
  in.normals = f.normal.data();
  in.rays = rays;
  return render::ambientOcclusion(in);
}

}  // namespace

TEST(Occlusion, AFlatMapIsOneEverywhere) {
  const Field f = hemisphere(32, 0, 0.5, 0.5);
  for (const OcclusionTracer tracer : {OcclusionTracer::Horizon, OcclusionTracer::March})
    for (const float v : occlusionOf(f, 16, tracer)) EXPECT_EQ(v, 1.0f);
}

// A normal tilted by β on a flat field: the sky (z > 0) holds the share (1 + cos β) / 2 of
// its cosine lobe, the rest lies under the field. The horizons cut each slice at the
// normal's own horizon (MATH.md 10.9); 64 azimuths integrate it to 1e-3.
TEST(Occlusion, ATiltedNormalOnAFlatFieldSeesTheSkysShareOfItsLobe) {
  for (const double beta : {0.3, 0.9, 1.4}) {
    Field f = hemisphere(16, 0, 0.5, 0.5);
    for (size_t t = 0; t < f.height.size(); ++t) {
      f.normal[3 * t] = float(std::sin(beta) * 0.6);
      f.normal[3 * t + 1] = float(std::sin(beta) * 0.8);
      f.normal[3 * t + 2] = float(std::cos(beta));
    }
    const double expected = (1 + std::cos(beta)) / 2;
    const std::vector<float> horizon = occlusionOf(f, 64);
    for (const float v : horizon) EXPECT_NEAR(v, expected, 1e-3) << beta;
    // The rays agree within their sampling error (256 rays a texel, 256 texels).
    double mean = 0;
    for (const float v : occlusionOf(f, 256, OcclusionTracer::March)) mean += v;
    EXPECT_NEAR(mean / double(f.height.size()), expected, 0.01) << beta;
  }
}

// At the bottom of a hemisphere of radius r the opening (radius r, r above) spans a cone
// of half-angle 45° about the normal: the cosine-weighted share sin²45° = 1/2 sees out.
TEST(Occlusion, AHemisphericalPitsCentreMatchesItsClosedForm) {
  // r 0.1 (19.2 texels): every wall the centre sees is nearer than the reach (2 r cos 45°
  // < 0.25).
  const int n = 192;
  const Field f = hemisphere(n, 0.1, 0.5 + 0.5 / n, 0.5 + 0.5 / n);
  const std::vector<float> ao = occlusionOf(f, 64);
  // The texels' rim, the first flat texel, lies up to a texel outside r: the opening is
  // wider (0.534 at 9.6 texels a radius, the march's 4096 rays 0.530; 0.515 here).
  EXPECT_NEAR(ao[size_t(n / 2) * n + n / 2], 0.5, 0.02);
  EXPECT_EQ(ao[0], 1.0f);  // outside the pit, on the flat: nothing above
}

// From any point of a sphere's inner surface the form factor to a part of the sphere is
// that part's share of its area; the rays through the pit's opening would meet the upper
// half: every point of the hemisphere's wall sees A = 1/2 (MATH.md section 10.9), which
// rays cast along the mirrored normal (+v taken for the rows' +y) fall far short of.
TEST(Occlusion, EveryPointOfAHemisphericalPitsWallSeesHalf) {
  // r 0.15 (19 texels), the reach past the widest chord (2 r).
  const int n = 128;
  const double r = 0.15;
  const Field f = hemisphere(n, r, 0.5, 0.5);
  for (const OcclusionTracer tracer : {OcclusionTracer::Horizon, OcclusionTracer::March}) {
    const std::vector<float> ao =
        occlusionOf(f, tracer == OcclusionTracer::March ? 256 : 64, tracer, 0.5);
    double sum = 0, worst = 0;
    int count = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double rho = std::hypot((x + 0.5) / n - 0.5, (y + 0.5) / n - 0.5);
        if (rho < 0.3 * r || rho > 0.7 * r) continue;
        sum += ao[size_t(y) * n + x];
        worst = std::max(worst, std::abs(ao[size_t(y) * n + x] - 0.5));
        ++count;
      }
    ASSERT_GT(count, 400);
    // 256 rays on each of > 400 texels: sampling error about 0.002; the facets add some
    // (0.512 for the rays, 0.513 for the horizons, each texel's within 0.017 of 1/2).
    EXPECT_NEAR(sum / count, 0.5, 0.02);
    if (tracer == OcclusionTracer::Horizon) {
      EXPECT_LT(worst, 0.03);
    }
  }
}

// The march and Embree meet the same triangles: ray by ray the same answers, so the same
// maps but for rays that graze an edge (at most one ray in a texel here).
TEST(Occlusion, TheMarchMatchesEmbreeTexelByTexel) {
  const int n = 64;
  Field f = hemisphere(n, 0.2, 0.3, 0.6);
  const Field g = hemisphere(n, 0.12, 0.8, 0.1);
  for (size_t t = 0; t < f.height.size(); ++t)
    if (g.height[t] < f.height[t]) {
      f.height[t] = g.height[t];
      for (int c = 0; c < 3; ++c) f.normal[3 * t + c] = g.normal[3 * t + c];
    }
  const std::vector<float> a = occlusionOf(f, 64, OcclusionTracer::March),
                           b = occlusionOf(f, 64, OcclusionTracer::Embree);
  int differ = 0, inside = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    EXPECT_LE(std::abs(a[t] - b[t]), 1.0f / 64 + 1e-6f) << t;
    differ += a[t] != b[t];
    inside += a[t] < 0.9f;
  }
  EXPECT_LE(differ, 4);
  EXPECT_GT(inside, 500);  // the pits occlude: a test that can fail
}

TEST(Occlusion, APitAcrossTheTilesCornerIsOccludedAsOneInTheMiddle) {
  const int n = 64;
  const Field middle = hemisphere(n, 0.15, 0.5, 0.5), corner = hemisphere(n, 0.15, 0, 0);
  const std::vector<float> a = occlusionOf(middle, 64), b = occlusionOf(corner, 64);
  // The corner's map is the middle's shifted by half a tile; so must its occlusion be,
  // within the digital lines' rounding (a line through a texel may pass half a texel
  // differently through the shifted pit).
  double worst = 0, inside = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float va = a[size_t(y) * n + x], vb = b[size_t((y + n / 2) % n) * n + (x + n / 2) % n];
      worst = std::max(worst, double(std::abs(va - vb)));
      inside += va < 0.9;
    }
  EXPECT_LT(worst, 0.03);  // 0.017
  EXPECT_GT(inside, 100);  // the pit occludes: a test that can fail
}

// A map of pits, 128 x 96 texels (not square: the azimuths are in tile units), its
// raster's height and normals.
Field pitsMap() {
  scratch::PitDistribution d;
  d.radius = {0.03, 0.07, false};
  d.stretch = {1, 3, false};
  scratch::GenerateOptions g;
  g.count = 60;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = 128;
  o.height = 96;
  o.samples = 2;
  scratch::RasterMaps maps = scratch::rasterize(field, o);
  Field f;
  f.n = o.width;
  f.m = o.height;
  f.height = std::move(maps.height);
  f.normal = std::move(maps.normal);
  return f;
}

// The horizons against the rays on a pits map, both looking 0.6 tile far (past every pit,
// so that the horizons' longer reach changes nothing): a height field's visibility is its
// horizon's, so what differs is the sampling (64 azimuths against 512 rays a texel) and the
// digital lines' texels against the march's triangles (MATH.md 10.9).
TEST(Occlusion, TheHorizonsMatchTheMarchOnAPitsMap) {
  const Field f = pitsMap();
  const std::vector<float> horizon = occlusionOf(f, 64, OcclusionTracer::Horizon, 0.6),
                           march = occlusionOf(f, 512, OcclusionTracer::March, 0.6);
  double meanH = 0, meanM = 0, squares = 0, worst = 0;
  int inside = 0;
  for (size_t t = 0; t < horizon.size(); ++t) {
    meanH += horizon[t];
    meanM += march[t];
    squares += (horizon[t] - march[t]) * (horizon[t] - march[t]);
    worst = std::max(worst, double(std::abs(horizon[t] - march[t])));
    inside += march[t] < 0.9f;
  }
  const double count = double(horizon.size());
  // Measured: means 0.8411 and 0.8454, RMSE 0.014 (the rays' own noise, binomial at 512
  // rays, about 0.015), worst texel 0.077.
  EXPECT_NEAR(meanH / count, meanM / count, 0.008);
  EXPECT_LT(std::sqrt(squares / count), 0.02);
  EXPECT_LT(worst, 0.15);
  EXPECT_GT(inside, 1500);  // the pits occlude: a test that can fail
}

// The horizons' sums run over the azimuths in order, each texel written by one line an
// azimuth: the same bytes on 1, 2 and 4 threads (on any machine: TBB let run 4 workers).
TEST(Occlusion, TheHorizonsAreTheSameBytesForAnyThreadCount) {
  const Field f = pitsMap();
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 4);
  std::vector<std::vector<float>> maps;
  for (const int threads : {1, 2, 4}) {
    tbb::task_arena arena(threads);
    arena.execute([&] { maps.push_back(occlusionOf(f, 24)); });
  }
  for (size_t k = 1; k < maps.size(); ++k) {
    ASSERT_EQ(maps[k].size(), maps[0].size());
    EXPECT_EQ(std::memcmp(maps[k].data(), maps[0].data(), maps[0].size() * sizeof(float)), 0);
  }
}

TEST(Occlusion, EachMipIsTheMeanOfItsFootprint) {
  const Field f = hemisphere(16, 0.3, 0.5, 0.5);
  const std::vector<float> ao = occlusionOf(f, 64);
  const auto chain = render::occlusionMips(ao, 16, 16);
  ASSERT_EQ(chain.size(), 5u);
  double mean = 0;
  for (const float v : ao) mean += v;
  mean /= double(ao.size());
  EXPECT_NEAR(chain.back()[0], mean, 1e-5);
  EXPECT_NEAR(chain[1][0], (ao[0] + ao[1] + ao[16] + ao[17]) / 4, 1e-6);
}

// Frankot and Chellappa's integration (render/fourier.h, MATH.md 10.8) of the normals of
// H = a sin(2π x) cos(4π y) + b cos(2π 3y) gives H back (less its maximum) to within the
// float's error, with y the rows and the normals in OpenGL (+v = -y).
TEST(Occlusion, ANormalMapsIntegratedHeightIsTheFieldsOwn) {
  const int w = 48, h = 40;
  const double a = 0.01, b = 0.004, pi = 3.14159265358979323846;
  std::vector<float> normals(3 * size_t(w) * h), field(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = double(x) / w, v = double(y) / h;
      const double hz = a * std::sin(2 * pi * u) * std::cos(4 * pi * v) + b * std::cos(6 * pi * v);
      const double hu = a * 2 * pi * std::cos(2 * pi * u) * std::cos(4 * pi * v);
      const double hrow = -a * 4 * pi * std::sin(2 * pi * u) * std::sin(4 * pi * v) -
                          b * 6 * pi * std::sin(6 * pi * v);
      // n = (-dH/du, -dH/dv, 1), dH/dv = -dH/drow.
      const double nx = -hu, ny = hrow, len = std::sqrt(nx * nx + ny * ny + 1);
      const size_t t = size_t(y) * w + x;
      normals[3 * t] = float(nx / len);
      normals[3 * t + 1] = float(ny / len);
      normals[3 * t + 2] = float(1 / len);
      field[t] = float(hz);
    }
  const std::vector<float> z = render::integrateNormals(w, h, normals, 100);
  ASSERT_EQ(z.size(), field.size());
  const float top = *std::max_element(field.begin(), field.end());
  double worst = 0;
  for (size_t t = 0; t < z.size(); ++t)
    worst = std::max(worst, std::abs(double(z[t]) - (field[t] - top)));
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(*std::max_element(z.begin(), z.end()), 0.0f);
}
