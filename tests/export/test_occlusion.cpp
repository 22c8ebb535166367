// The ambient occlusion of a periodic height field (render/occlusion.h, MATH.md section
// 10.9): a flat map gives 1 everywhere, the centre of a hemispherical pit its closed form
// (the cosine-weighted share of a 45° cone: 1/2), a pit across the tile's corner the same
// occlusion as that pit in the middle (seamless), and the mips the means of their
// footprints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "oiio/fourier.h"
#include "reference/occlusion.h"

namespace {

// A hemispherical pit of radius r (tile units) centred at (cx, cy) on an n x n tile,
// wrapped, row 0 at the top; its unit normals (towards the sphere's centre), OpenGL (+v up,
// along the rows' -y).
struct Field {
  int n = 0;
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

std::vector<float> occlusionOf(const Field& f, int rays,
                               render::OcclusionTracer tracer = render::OcclusionTracer::March,
                               double reach = 0.25) {
  render::OcclusionInput in;
  in.tracer = tracer;
  in.reach = reach;
  in.width = in.height = f.n;
  in.heights = f.height.data();
  in.normals = f.normal.data();
  in.rays = rays;
  return render::ambientOcclusion(in);
}

}  // namespace

TEST(Occlusion, AFlatMapIsOneEverywhere) {
  const Field f = hemisphere(32, 0, 0.5, 0.5);
  for (const float v : occlusionOf(f, 16)) EXPECT_EQ(v, 1.0f);
}

// At the bottom of a hemisphere of radius r the opening (radius r, r above) spans a cone
// of half-angle 45° about the normal: the cosine-weighted share sin²45° = 1/2 sees out.
TEST(Occlusion, AHemisphericalPitsCentreMatchesItsClosedForm) {
  // r 0.1: every wall the centre sees is nearer than the reach (2 r cos 45° < 0.25).
  const int n = 96;
  const Field f = hemisphere(n, 0.1, 0.5 + 0.5 / n, 0.5 + 0.5 / n);
  const std::vector<float> ao = occlusionOf(f, 2048);
  const double centre = ao[size_t(n / 2) * n + n / 2];
  // 2048 stratified rays: sampling error under 0.01; the grid's facets (9.6 texels a
  // radius) add some.
  EXPECT_NEAR(centre, 0.5, 0.03);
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
  const std::vector<float> ao = occlusionOf(f, 256, render::OcclusionTracer::March, 0.5);
  double sum = 0;
  int count = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double rho = std::hypot((x + 0.5) / n - 0.5, (y + 0.5) / n - 0.5);
      if (rho < 0.3 * r || rho > 0.7 * r) continue;
      sum += ao[size_t(y) * n + x];
      ++count;
    }
  ASSERT_GT(count, 400);
  // 256 rays on each of > 400 texels: sampling error about 0.002; the facets add some.
  EXPECT_NEAR(sum / count, 0.5, 0.02);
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
  const std::vector<float> a = occlusionOf(f, 64),
                           b = occlusionOf(f, 64, render::OcclusionTracer::Embree);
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
  const std::vector<float> a = occlusionOf(middle, 256), b = occlusionOf(corner, 256);
  // The corner's map is the middle's shifted by half a tile; so must its occlusion be,
  // within the sampling noise of 256 rays (texel by texel streams differ).
  double worst = 0, inside = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float va = a[size_t(y) * n + x], vb = b[size_t((y + n / 2) % n) * n + (x + n / 2) % n];
      worst = std::max(worst, double(std::abs(va - vb)));
      inside += va < 0.9;
    }
  EXPECT_LT(worst, 0.12);
  EXPECT_GT(inside, 100);  // the pit occludes: a test that can fail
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
