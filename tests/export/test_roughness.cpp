// Unit normals and the widened lobe (libscratch/roughness.h, MATH.md section 10): the
// exponent ↔ variance ↔ α mappings, the glTF form, the rasteriser's normal length, and a
// texel's widened lobe held against the average of its sub-samples' lobes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "../scratch/pit_helper.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace {

using scratch::AsLobe;
using scratch::Pit;
using scratch::PitField;
using scratch::RasterOptions;

constexpr double kPi = std::numbers::pi;

using testing_scratch::pit;

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

struct V3 {
  double x, y, z;
};
V3 sub(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 scale(V3 a, double k) {
  return {a.x * k, a.y * k, a.z * k};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 normalize(V3 a) {
  return scale(a, 1 / std::sqrt(dot(a, a)));
}

// The AS lobe (MATH.md section 2) of `lobe` about the normal n: the frame (t', b', n)
// with t' = t made orthogonal to n, turned by lobe.rotation about n.
struct FramedLobe {
  V3 t, b, n;
  double ex, ey;
  FramedLobe(V3 normal, const AsLobe& lobe) : n(normalize(normal)), ex(lobe.ex), ey(lobe.ey) {
    const V3 t0 = normalize(sub({1, 0, 0}, scale(n, n.x))), b0 = cross(n, t0);
    const double c = std::cos(lobe.rotation), s = std::sin(lobe.rotation);
    t = {c * t0.x + s * b0.x, c * t0.y + s * b0.y, c * t0.z + s * b0.z};
    b = cross(n, t);
  }
  double operator()(V3 h) const {
    const double x = dot(h, t), y = dot(h, b), z = dot(h, n);
    if (z <= 0) return 0;
    const double u = x * x + y * y;
    const double l = u > 1e-12 ? 0.5 * std::log1p(-u) / u : -0.5;
    return std::sqrt((ex + 1) * (ey + 1)) / (2 * kPi) * std::exp((ex * x * x + ey * y * y) * l);
  }
};

// ∫ over the hemisphere on a grid of the unit disk (dω = dp / h.z).
template <class F>
double integrate(F&& f, int grid = 600) {
  double sum = 0;
  const double dp = 2.0 / grid;
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      const double x = -1 + (i + 0.5) * dp, y = -1 + (j + 0.5) * dp, r2 = x * x + y * y;
      if (r2 >= 1) continue;
      const double z = std::sqrt(1 - r2);
      sum += f(V3{x, y, z}) * dp * dp / z;
    }
  return sum;
}

TEST(Roughness, IsotropicSlopeVarianceIsExact) {
  // E[sx²] under the AS pdf D dω, integrated, against 1 / (e - 1) (section 10.1).
  for (double e : {5.0, 20.0, 100.0}) {
    const FramedLobe d({0, 0, 1}, {e, e, 0});
    const double mass = integrate(d, 1200);
    const double vx = integrate([&](V3 h) { return d(h) * (h.x / h.z) * (h.x / h.z); }, 1200);
    EXPECT_NEAR(mass, 1, 2e-3) << e;
    EXPECT_NEAR(vx / mass, scratch::asSlopeVariance(e), 0.01 * scratch::asSlopeVariance(e)) << e;
  }
}

TEST(Roughness, MappingsInvert) {
  for (double e : {1.5, 2.0, 10.0, 200.0, 1e4, 1e6}) {
    EXPECT_NEAR(scratch::asExponentFromVariance(scratch::asSlopeVariance(e)), e, 1e-9 * e);
    EXPECT_NEAR(scratch::asExponentFromGgxAlpha(scratch::ggxAlphaFromAsExponent(e)), e, 1e-9 * e);
  }
  // α² = 2 / (e - 1): e = 3 is α = 1, the roughest glTF lobe.
  EXPECT_NEAR(scratch::ggxAlphaFromAsExponent(3), 1, 1e-12);
  // Below the floor, exponents are read as kMinLobeExponent: finite variance, no NaN.
  EXPECT_EQ(scratch::asSlopeVariance(0), scratch::asSlopeVariance(scratch::kMinLobeExponent));
  EXPECT_TRUE(std::isfinite(scratch::asSlopeVariance(-5)));
  for (double rot : {-0.7, -0.3, 0.0, 0.2, 0.78}) {
    const AsLobe l = scratch::lobeFromCovariance(scratch::lobeCovariance({150, 12, rot}));
    EXPECT_NEAR(l.ex, 150, 1e-6);
    EXPECT_NEAR(l.ey, 12, 1e-8);
    EXPECT_NEAR(l.rotation, rot, 1e-9);
  }
}

TEST(Roughness, GltfLobe) {
  // Isotropic: no anisotropy, α = roughness².
  const scratch::GltfLobe iso = scratch::gltfLobe({41, 41, 0});
  EXPECT_NEAR(iso.anisotropyStrength, 0, 1e-6);
  EXPECT_NEAR(iso.roughness * iso.roughness, scratch::ggxAlphaFromAsExponent(41), 1e-12);
  // Brushed along t (ex > ey): the rougher axis is b, and α there is mix(α, 1, s²).
  const scratch::GltfLobe br = scratch::gltfLobe({200, 10, 0});
  EXPECT_NEAR(std::abs(br.direction), kPi / 2, 1e-9);
  const double a = br.roughness * br.roughness, s2 = br.anisotropyStrength * br.anisotropyStrength;
  EXPECT_NEAR(a, scratch::ggxAlphaFromAsExponent(200), 1e-12);
  EXPECT_NEAR(a + (1 - a) * s2, scratch::ggxAlphaFromAsExponent(10), 1e-12);
  // Rougher than glTF's α = 1 is clamped there.
  const scratch::GltfLobe rough = scratch::gltfLobe({1.2, 1.2, 0});
  EXPECT_NEAR(rough.roughness, 1, 1e-12);
  EXPECT_NEAR(rough.anisotropyStrength, 0, 1e-12);
}

TEST(Roughness, UnitNormalsByDefaultMeanOnRequest) {
  const PitField field({pit(0.5, 0.5, 0.25)});
  RasterOptions o;
  o.width = o.height = 64;
  o.samples = 8;
  o.centred = true;
  ASSERT_EQ(o.normalLength, scratch::NormalLength::Unit);
  const scratch::RasterMaps unit = scratch::rasterize(field, o);
  o.normalLength = scratch::NormalLength::Mean;
  const scratch::RasterMaps mean = scratch::rasterize(field, o);
  double shortest = 1, worstUnit = 0, worstDirection = 0;
  for (size_t t = 0; t < 64 * 64; ++t) {
    const float* u = &unit.normal[3 * t];
    const float* m = &mean.normal[3 * t];
    const double lu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double lm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    shortest = std::min(shortest, lm);
    worstUnit = std::max(worstUnit, std::abs(lu - 1));
    for (int k = 0; k < 3; ++k)
      worstDirection = std::max(worstDirection, std::abs(u[k] - m[k] / lm));
  }
  EXPECT_LT(shortest, 0.9);  // the rim's texels: what Unit renormalises
  EXPECT_LT(worstUnit, 1e-6);
  EXPECT_LT(worstDirection, 1e-6);
}

TEST(Roughness, WidenedLobeMatchesTheAverageOfItsSubSamples) {
  // Per texel, the mixture of the sub-samples' lobes (each the base lobe about its own
  // normal) against one lobe about the unit mean normal, widened by the texel's slope
  // covariance (section 10.3), and against the base lobe unwidened. Distance: ∫ |D̄ - D| dω
  // (L1 of two densities, in [0, 2]).
  const int side = 32, n = 8;
  const PitField field({pit(0.5, 0.5, 0.2, 0.3, 0.4, 1.5)});
  RasterOptions o;
  o.width = o.height = side;
  o.samples = n;
  o.centred = true;
  o.wantMoments = true;
  const scratch::SurfaceMap map = scratch::surfaceFromRaster(scratch::rasterize(field, o));
  const AsLobe base{120, 30, 0};
  const scratch::MaterialMaps mat = scratch::materialMaps(map, base);

  int tested = 0;
  double worstWidened = 0, worstRatio = 0, sumRatio = 0;
  for (int j = 0; j < side && tested < 10; ++j)
    for (int i = 0; i < side && tested < 10; ++i) {
      const size_t t = size_t(j * side + i);
      const scratch::SlopeCovariance c = scratch::momentCovariance(&map.moments[5 * t]);
      // Texels whose spread is comparable to the lobe's (1/120 .. 1/30): where widening
      // matters, and where the normals still tilt moderately.
      const double spread = c.xx + c.yy;
      if (spread < 4e-3 || spread > 0.05) continue;
      std::vector<FramedLobe> subs;
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          const scratch::Vec2 x{(i + (a + 0.5) / n) / side, 1 - (j + (b + 0.5) / n) / side};
          const scratch::Vec3 sn = field.at(x).normal;
          subs.emplace_back(V3{sn.x, sn.y, sn.z}, base);
        }
      const V3 nbar{map.normal[3 * t], map.normal[3 * t + 1], map.normal[3 * t + 2]};
      const FramedLobe widened(nbar, {mat.lobe[3 * t], mat.lobe[3 * t + 1], mat.lobe[3 * t + 2]});
      const FramedLobe narrow(nbar, base);
      auto mixture = [&](V3 h) {
        double s = 0;
        for (const auto& d : subs) s += d(h);
        return s / double(subs.size());
      };
      const double dWide = integrate([&](V3 h) { return std::abs(mixture(h) - widened(h)); }, 300);
      const double dNarrow = integrate([&](V3 h) { return std::abs(mixture(h) - narrow(h)); }, 300);
      worstWidened = std::max(worstWidened, dWide);
      worstRatio = std::max(worstRatio, dWide / dNarrow);
      sumRatio += dWide / dNarrow;
      ++tested;
    }
  RecordProperty("texels", tested);
  RecordProperty("worst_l1_widened", sci(worstWidened));
  RecordProperty("worst_l1_ratio_widened_to_unwidened", sci(worstRatio));
  RecordProperty("mean_l1_ratio_widened_to_unwidened", sci(sumRatio / tested));
  // Measured: L1 0.006 to 0.17, ratio 0.12 to 0.51 (mean 0.24). Without the change to
  // the normal's frame (J C Jᵀ) the ratio reached 0.9.
  ASSERT_GE(tested, 6);
  EXPECT_LT(worstWidened, 0.25);
  EXPECT_LT(worstRatio, 0.6);
  EXPECT_LT(sumRatio / tested, 0.35);
}

TEST(Roughness, MaterialMapsRefuseAMapWithoutMoments) {
  scratch::SurfaceMap m;
  m.width = m.height = 2;
  m.normal.assign(12, 0.0f);
  EXPECT_THROW(scratch::materialMaps(m, {10, 10, 0}), std::invalid_argument);
}

}  // namespace
