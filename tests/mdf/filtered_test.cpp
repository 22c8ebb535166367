// The filtered techniques of libmdf (mdf/filtered.h, MATH.md section 16): the footprint
// from moments, the widened lobes' integrals, and their stability over covariances from
// 1e-12 to 1e8.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mdf/filtered.h"
#include "test_support.h"

namespace {

using mdf::Lobe;
using mdf::SlopeCov;
using mdf::Tilt;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;

mdftest::DiskQuadOptions options() {
  mdftest::DiskQuadOptions o;
  o.absTol = o.relTol = 1e-7;
  o.innerRel = 1e-8;
  o.anglePanels = 16;
  o.radialPanels = 20;
  return o;
}

Vec3<double> normalAt(double r, double degrees) {
  const double a = degrees * kPi / 180;
  return Tilt<double>::fromDelta(Vec2<double>(r * std::cos(a), r * std::sin(a))).normal();
}

// ∫ D (ñ·h)^k dω of the filtered technique, over the domain its lobe lives on.
double integrate(Variant v, const Lobe<double>& lobe, Vec3<double> n, const SlopeCov<double>& c,
                 bool projected) {
  auto f = [&](Vec3<double> h) {
    const double d = mdf::filteredMdf(v, lobe, n, c, h);
    return projected ? d * std::max(glm::dot(h, n), 0.0) : d;
  };
  const Tilt<double> tilt = Tilt<double>::fromNormal(n);
  if (v == Variant::Frame) return mdftest::integrateHemisphereAbout(f, n, options()).value;
  return mdftest::integrateBaseHemisphere(f, tilt.delta, tilt.c, options()).value;
}

TEST(Footprint, FromMomentsSubtractsTheMeanSlopesOuterProduct) {
  const mdf::Footprint<double> f = mdf::footprintFromMoments(0.2, -0.1, 0.05, 0.03, -0.01);
  EXPECT_NEAR(f.cov.xx, 0.05 - 0.04, 1e-15);
  EXPECT_NEAR(f.cov.yy, 0.03 - 0.01, 1e-15);
  EXPECT_NEAR(f.cov.xy, -0.01 + 0.02, 1e-15);
  EXPECT_NEAR(f.normal.x / f.normal.z, 0.2, 1e-15);
  EXPECT_NEAR(f.normal.y / f.normal.z, -0.1, 1e-15);
  // One slope: no covariance, whatever the rounding of its square.
  const float s = 0.3f;
  const mdf::Footprint<float> one = mdf::footprintFromMoments(s, s, s * s, s * s, s * s);
  EXPECT_TRUE(one.cov.zero());
}

TEST(WidenedLobe, ZeroCovarianceIsTheTechniqueItself) {
  const Lobe<double> lobe(200, 10);
  const Vec3<double> n = normalAt(0.6, 40), l = glm::normalize(Vec3<double>(0.3, 0.2, 1)),
                     v = glm::normalize(Vec3<double>(-0.1, 0.4, 1));
  for (Variant var : mdf::kAllVariants) {
    mdf::Material<double> m{var, lobe, Vec3<double>(0.9)};
    const Vec3<double> a = mdf::filteredSpecularBrdf(m, n, {}, l, v);
    const Vec3<double> b = mdf::specularBrdf(m, Tilt<double>::fromNormal(n), l, v);
    EXPECT_EQ(a, b) << mdf::variantName(var);
  }
}

TEST(WidenedLobe, AddsTheCovarianceAtTheFlatTilt) {
  // At ñ = z every G is I: the variances add, exponents e = 1 + 1/(1/(e0 - 1) + C).
  const Tilt<double> flat;
  const SlopeCov<double> c{0.01, 0.002, 0};
  for (Variant var : {Variant::Frame, Variant::Mdf, Variant::MdfJacobian, Variant::Mobius}) {
    const mdf::WidenedLobe<double> w =
        mdf::widenedLobe(Lobe<double>(201, 11), mdf::covarianceInLobeDomain(var, flat, c));
    EXPECT_NEAR(w.lobe.ex, 1 + 1 / (0.005 + 0.01), 1e-9);
    EXPECT_NEAR(w.lobe.ey, 1 + 1 / (0.1 + 0.002), 1e-9);
    EXPECT_NEAR(w.rotation, 0, 1e-15);
  }
  // A covariance along the diagonal turns the lobe of an isotropic base by π/4.
  const mdf::WidenedLobe<double> d =
      mdf::widenedLobe(Lobe<double>(101, 101), SlopeCov<double>{0.01, 0.01, 0.005});
  EXPECT_NEAR(std::abs(d.rotation), kPi / 4, 1e-12);
  EXPECT_NEAR(d.lobe.ex, 1 + 1 / 0.025, 1e-9);
  EXPECT_NEAR(d.lobe.ey, 1 + 1 / 0.015, 1e-9);
}

TEST(WidenedLobe, GltfAddsTwiceTheCovarianceToAlphaSquared) {
  mdf::GltfAnisotropy<double> g;
  g.alphaRoughness = 0.1;
  g.strength = 0;
  const mdf::GltfAnisotropy<double> w = mdf::widenedGltf(g, SlopeCov<double>{0.02, 0.005, 0});
  EXPECT_NEAR(w.alphaT(), std::sqrt(0.01 + 0.04), 1e-12);
  EXPECT_NEAR(w.alphaB(), std::sqrt(0.01 + 0.01), 1e-12);
  EXPECT_NEAR(std::abs(w.direction.x), 1, 1e-12);
}

// The densities stay densities, and their widened lobes reflect no more than they
// receive: ∫ D (ñ·h) dω <= 1 (the furnace bound of MATH.md section 16). mdf is no density
// (its integral grows with the tilt, MATH.md section 5): its widened lobe is left out.
TEST(WidenedLobe, IntegratesToOneProjectedAtMost) {
  const std::vector<SlopeCov<double>> covs = {
      {1e-3, 1e-4, 0}, {0.05, 0.02, 0.02}, {0.5, 0.1, -0.2}};
  const std::vector<std::pair<double, double>> tilts = {{0, 0}, {0.4, 30}, {0.8, 200}};
  for (Variant var : {Variant::Frame, Variant::MdfJacobian, Variant::Mobius}) {
    for (const SlopeCov<double>& c : covs)
      for (auto [r, deg] : tilts) {
        const Vec3<double> n = normalAt(r, deg);
        const Lobe<double> lobe(200, 10);
        const double projected = integrate(var, lobe, n, c, true);
        EXPECT_LE(projected, 1 + 1e-6) << mdf::variantName(var) << " r=" << r << " cxx=" << c.xx;
        EXPECT_NEAR(integrate(var, lobe, n, c, false), 1, 1e-4)
            << mdf::variantName(var) << " r=" << r << " cxx=" << c.xx;
      }
  }
}

// Covariances from tiny to huge, at tilts to the extreme of MATH.md section 8: D finite
// and >= 0, the BRDF finite.
TEST(WidenedLobe, StableForTinyAndHugeCovariances) {
  const std::vector<double> scales = {1e-12, 1e-6, 1e-2, 1, 1e4, 1e8};
  const std::vector<double> radii = {0, 0.5, 0.99, 1 - 1e-6};
  const std::vector<Lobe<float>> lobes = {Lobe<float>(0, 0), Lobe<float>(200, 10),
                                          Lobe<float>(1e6f, 1e2f)};
  int checked = 0;
  for (double s : scales)
    for (double r : radii)
      for (const Lobe<float>& lobe : lobes)
        for (Variant var : mdf::kAllVariants) {
          const Vec3<double> nd = normalAt(r, 70);
          const Vec3<float> n(float(nd.x), float(nd.y), float(nd.z));
          const SlopeCov<float> c{float(s), float(0.3 * s), float(-0.2 * s)};
          for (int k = 0; k < 24; ++k) {
            const float a = 2 * float(kPi) * float(k) / 24, z = float(k % 6) / 5.0f;
            const float rr = std::sqrt(std::max(0.0f, 1 - z * z));
            const Vec3<float> h(rr * std::cos(a), rr * std::sin(a), z);
            const float d = mdf::filteredMdf(var, lobe, n, c, h);
            ASSERT_TRUE(std::isfinite(d) && d >= 0)
                << mdf::variantName(var) << " s=" << s << " r=" << r << " D=" << d;
            mdf::Material<float> m{var, lobe, Vec3<float>(0.9f)};
            const Vec3<float> f = mdf::filteredSpecularBrdf(m, n, c, h, glm::normalize(h + n));
            ASSERT_TRUE(std::isfinite(f.x) && f.x >= 0) << mdf::variantName(var) << " s=" << s;
            ++checked;
          }
        }
  EXPECT_GT(checked, 1000);
}

}  // namespace
