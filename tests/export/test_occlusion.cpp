// The ambient occlusion of a periodic height field (render/occlusion.h, MATH.md section
// 10.9): a flat map gives 1 everywhere, the centre of a hemispherical pit its closed form
// (the cosine-weighted share of a 45° cone: 1/2), a pit across the tile's corner the same
// occlusion as that pit in the middle (seamless), and the mips the means of their
// footprints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "reference/occlusion.h"

namespace {

// A hemispherical pit of radius r (tile units) centred at (cx, cy) on an n x n tile,
// wrapped; its unit normals (pointing into the cavity's open side).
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
        nn[1] = float(-dy / r);
        nn[2] = float(z / r);
      }
    }
  return f;
}

std::vector<float> occlusionOf(const Field& f, int rays) {
  render::OcclusionInput in;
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
