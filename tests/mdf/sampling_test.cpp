// Chi-square tests of the exact samplers of sampling.h against their densities, after
// pbrt-v4 (src/pbrt/bsdfs_test.cpp): 1e6 samples from a fixed seed, bins over (cos θ, φ),
// expected counts from integrating the density over each bin, cells with an expected
// count under 5 pooled, significance α = 0.01.
//
// θ and φ are taken about the axis of the lobe (the pole for aniso, ñ for the others),
// and cos θ enters through w = 1 - exp(-k (1 - cos θ)) with k of the order of the
// exponents: a monotone change of the cos θ axis that spreads a lobe of exponent 1e2
// over all the bins instead of the first one (w covers the whole sphere). The bins are
// uniform in w and φ; the integral over each is taken in (cos θ, φ), dω = d cos θ dφ.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "mdf/sampling.h"
#include "test_support.h"

namespace {

using mdf::Lobe;
using mdf::Tilt;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;
constexpr int kSamples = 1000000;
constexpr double kAlpha = 0.01;
constexpr int kThetaBins = 40, kPhiBins = 80;

// 6-point Gauss–Legendre on [-1, 1] (across a bin in φ).
constexpr std::array<double, 6> kGlX = {-0.9324695142031521, -0.6612093864662645,
                                        -0.2386191860831969, 0.2386191860831969,
                                        0.6612093864662645,  0.9324695142031521};
constexpr std::array<double, 6> kGlW = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                        0.4679139345726910, 0.3607615730481386, 0.1713244923791704};

struct SamplerCase {
  Variant variant;
  Lobe<double> lobe;
  double r, degrees;  // the tilt
  bool useFloat;
  // Scales k of the binning; the Möbius warp shrinks the lobe by up to c = 1 - |Δ|²
  // (its derivative at 0), i.e. 1 - cos θ by up to c².
  double kScale = 1;

  Tilt<double> tilt() const {
    const double a = degrees * kPi / 180;
    return Tilt<double>::fromDelta(Vec2<double>(r * std::cos(a), r * std::sin(a)));
  }
  std::string name() const {
    std::ostringstream s;
    std::string v(mdf::variantName(variant));
    for (char& ch : v)
      if (ch == '-') ch = '_';
    s << v << "_ex" << lobe.ex << "_ey" << lobe.ey << "_tilt" << int(std::lround(100 * r)) << "_at"
      << int(degrees) << (useFloat ? "_float" : "_double");
    return s.str();
  }
};

// How GoogleTest (and so CTest) names a case.
void PrintTo(const SamplerCase& c, std::ostream* os) {
  *os << c.name();
}

// The binning: w = 1 - exp(-k (1 - cos θ)) in kThetaBins, φ in kPhiBins, about `axis`.
struct Binning {
  mdftest::Basis basis;
  double k;
  double wMax;

  Binning(Vec3<double> axis, Lobe<double> lobe, double kScale = 1)
      : basis(axis), k(0.5 * kScale * std::sqrt((lobe.ex + 1) * (lobe.ey + 1))) {
    wMax = -std::expm1(-2 * k);
  }
  // wMax rounds to 1 for k > 19: the last edge is then log1p(-1) = -inf, i.e. cos θ = -1.
  double cosThetaAt(double w) const { return std::max(-1.0, 1 + std::log1p(-w) / k); }
  int index(Vec3<double> h) const {
    const double cosTheta = std::clamp(glm::dot(h, basis.m), -1.0, 1.0);
    const double w = -std::expm1(-k * (1 - cosTheta));
    const int i = std::min(kThetaBins - 1, int(w / wMax * kThetaBins));
    const int j = std::min(kPhiBins - 1, int(basis.phi(h) / (2 * kPi) * kPhiBins));
    return i * kPhiBins + j;
  }
};

// N · ∫ over each bin of the density (double precision): 6-point Gauss in φ, adaptive
// Gauss–Kronrod in cos θ. The bins far out in w span a wide range of cos θ (the last one
// reaches cos θ = -1) over which the lobe may still decay steeply from the top edge, so
// that range starts with panels that shrink geometrically towards the top edge, down to
// 1/8 of the lobe scale max(k, e_max) in 1 - cos θ.
template <class Density>
std::vector<double> expectedCounts(const Binning& bins, Lobe<double> lobe, const Density& density) {
  const double scale = std::max(bins.k, std::max(lobe.ex, lobe.ey) + 1);
  std::vector<double> expected(kThetaBins * kPhiBins, 0.0);
  for (int i = 0; i < kThetaBins; ++i) {
    const double muTop = bins.cosThetaAt(bins.wMax * i / kThetaBins);
    const double muBottom = bins.cosThetaAt(bins.wMax * (i + 1) / kThetaBins);
    const double width = muTop - muBottom;
    const int panels =
        std::clamp(int(std::ceil(std::log(8 * width * scale) / std::log(4.0))), 1, 14);
    const std::vector<double> breaks = mdftest::geometricBreaks(width, 0.25, panels);
    for (int j = 0; j < kPhiBins; ++j) {
      const double phi0 = 2 * kPi * j / kPhiBins, phi1 = 2 * kPi * (j + 1) / kPhiBins;
      // g(d) = ∫ D dφ over the bin at cos θ = muTop - d.
      auto g = [&](double d) {
        const double mu = muTop - d;
        const double sinTheta = std::sqrt(std::max(0.0, 1 - mu * mu));
        double sum = 0;
        for (size_t b = 0; b < kGlX.size(); ++b) {
          const double phi = 0.5 * (phi0 + phi1) + 0.5 * (phi1 - phi0) * kGlX[b];
          const Vec3<double> h = mu * bins.basis.m + sinTheta * (std::cos(phi) * bins.basis.e1 +
                                                                 std::sin(phi) * bins.basis.e2);
          sum += kGlW[b] * density(h);
        }
        return sum * 0.5 * (phi1 - phi0);
      };
      expected[i * kPhiBins + j] =
          kSamples * mdftest::integrateAdaptive(g, breaks, 1e-12, 1e-8).value;
    }
  }
  return expected;
}

// Draws kSamples from sampleMdf<T> with a fixed seed and bins them; every sample must be a
// unit vector with a finite positive pdf equal to the density at it.
template <class T>
std::vector<double> observedCounts(const SamplerCase& c, const Binning& bins) {
  std::vector<double> observed(kThetaBins * kPhiBins, 0.0);
  const Tilt<double> td = c.tilt();
  const Tilt<T> tilt = Tilt<T>::fromDelta(mdftest::toPrecision<T>(td.delta));
  const Lobe<T> lobe{T(c.lobe.ex), T(c.lobe.ey)};
  mdftest::Rng rng(0x5eed0001);
  int bad = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Vec2<T> u(T(rng.uniform()), T(rng.uniform()));
    const std::optional<mdf::HalfVectorSample<T>> sample = mdf::sampleMdf(c.variant, lobe, tilt, u);
    if (!sample) {
      ADD_FAILURE() << "no sampler for " << mdf::variantName(c.variant);
      return observed;
    }
    const Vec3<double> h = mdftest::toDouble(sample->h);
    const double pdf = double(sample->pdf);
    if (!(std::abs(glm::length(h) - 1) < 1e-5) || !std::isfinite(pdf) || !(pdf > 0)) {
      if (++bad <= 5)
        ADD_FAILURE() << "sample " << s << ": h=(" << h.x << "," << h.y << "," << h.z
                      << ") pdf=" << pdf;
      continue;
    }
    observed[bins.index(h)] += 1;
  }
  return observed;
}

Vec3<double> lobeAxis(const SamplerCase& c) {
  return c.variant == Variant::Aniso ? Vec3<double>(0, 0, 1) : c.tilt().normal();
}

class SamplerChiSquare : public ::testing::TestWithParam<SamplerCase> {};

TEST_P(SamplerChiSquare, MatchesDensity) {
  const SamplerCase c = GetParam();
  const Tilt<double> tilt = c.tilt();
  const Binning bins(lobeAxis(c), c.lobe, c.kScale);
  const std::vector<double> expected = expectedCounts(
      bins, c.lobe, [&](Vec3<double> h) { return mdf::deformedMdf(c.variant, c.lobe, tilt, h); });
  double total = 0;
  for (double e : expected) total += e;
  // The density integrates to 1 and the bins cover the sphere: the expected counts must
  // add up to the sample count (this checks the binning and the per-bin quadrature).
  ASSERT_NEAR(total / kSamples, 1.0, 1e-5);
  const std::vector<double> observed =
      c.useFloat ? observedCounts<float>(c, bins) : observedCounts<double>(c, bins);
  const mdftest::ChiSquareResult r = mdftest::chiSquareTest(observed, expected);
  std::cout << "chi-square " << c.name() << ": statistic " << r.statistic << ", dof " << r.dof
            << ", p-value " << r.pValue << "\n";
  RecordProperty("p_value", std::to_string(r.pValue));
  EXPECT_EQ(r.observedWhereNoneExpected, 0);
  EXPECT_GT(r.dof, 500);  // the lobe is spread over many cells: the test has power
  EXPECT_GT(r.pValue, kAlpha) << "statistic " << r.statistic << " with " << r.dof << " dof";
}

INSTANTIATE_TEST_SUITE_P(
    Samplers, SamplerChiSquare,
    ::testing::Values(SamplerCase{Variant::Aniso, {20, 20}, 0, 0, false},
                      SamplerCase{Variant::Aniso, {100, 5}, 0, 0, false},
                      SamplerCase{Variant::Aniso, {1000, 50}, 0, 0, true},
                      SamplerCase{Variant::Frame, {20, 20}, 0.5, 30, false},
                      SamplerCase{Variant::Frame, {100, 5}, 0.9, 200, false},
                      SamplerCase{Variant::Frame, {100, 5}, 0.9, 200, true},
                      SamplerCase{Variant::MdfJacobian, {20, 20}, 0.5, 30, false},
                      SamplerCase{Variant::MdfJacobian, {100, 5}, 0.9, 60, false},
                      SamplerCase{Variant::MdfJacobian, {1000, 50}, 0.95, 0, false},
                      SamplerCase{Variant::MdfJacobian, {100, 5}, 0.9, 60, true},
                      SamplerCase{Variant::Mobius, {20, 20}, 0.5, 30, false},
                      SamplerCase{Variant::Mobius, {100, 5}, 0.9, 60, false},
                      // The Möbius warp narrows this lobe to an effective exponent of
                      // ~e/c² ≈ 1e5 (c = 1 - |Δ|² ≈ 0.1). It failed (p < 0.01) while the
                      // expected counts came from a fixed 6×6 Gauss rule on pieces of
                      // 2/(e_max + 1) in cos θ, far too coarse for that lobe: they summed to
                      // 0.9937 of the samples. Sampler and density were right; with the
                      // adaptive per-bin quadrature (and the sum checked to 1e-5) p = 0.31.
                      SamplerCase{Variant::Mobius, {1000, 50}, 0.95, 0, false, 30},
                      SamplerCase{Variant::Mobius, {100, 5}, 0.9, 60, true}),
    [](const ::testing::TestParamInfo<SamplerCase>& p) { return p.param.name(); });

// The same machinery must reject a sampler that does not match: samples of mdf-jacobian
// binned against the mobius density at the same tilt (the two lobes differ by a few
// percent), and samples of a lobe against the density of a lobe 5% narrower.
TEST(SamplerChiSquareControl, RejectsAMismatchedDensity) {
  {
    const SamplerCase c{Variant::MdfJacobian, {20, 20}, 0.5, 30, false};
    const Tilt<double> tilt = c.tilt();
    const Binning bins(lobeAxis(c), c.lobe);
    const std::vector<double> expected = expectedCounts(bins, c.lobe, [&](Vec3<double> h) {
      return mdf::deformedMdf(Variant::Mobius, c.lobe, tilt, h);
    });
    const mdftest::ChiSquareResult r =
        mdftest::chiSquareTest(observedCounts<double>(c, bins), expected);
    std::cout << "control (mdf-jacobian samples vs mobius density): p-value " << r.pValue << "\n";
    EXPECT_LT(r.pValue, 1e-6);
  }
  {
    const SamplerCase c{Variant::Aniso, {100, 5}, 0, 0, false};
    const Binning bins(lobeAxis(c), c.lobe);
    const Lobe<double> narrower{105, 5.25};
    const std::vector<double> expected = expectedCounts(bins, narrower, [&](Vec3<double> h) {
      return mdf::deformedMdf(Variant::Aniso, narrower, Tilt<double>{}, h);
    });
    const mdftest::ChiSquareResult r =
        mdftest::chiSquareTest(observedCounts<double>(c, bins), expected);
    std::cout << "control (aniso 100/5 samples vs 105/5.25 density): p-value " << r.pValue << "\n";
    EXPECT_LT(r.pValue, 1e-6);
  }
}

// The p-value function against values known in closed form or from tables.
TEST(ChiSquarePValue, MatchesKnownValues) {
  EXPECT_NEAR(mdftest::chiSquarePValue(6.634896601021214, 1), 0.01, 1e-9);  // table
  EXPECT_NEAR(mdftest::chiSquarePValue(3.841458820694124, 1), 0.05, 1e-9);  // table
  for (double x : {0.1, 1.0, 5.0, 30.0})
    EXPECT_NEAR(mdftest::chiSquarePValue(x, 2), std::exp(-x / 2), 1e-12);  // dof 2: e^(-x/2)
  // Large dof (the regime of the tests above); reference values from mpmath's gammainc.
  EXPECT_NEAR(mdftest::chiSquarePValue(3179.0, 3000), 0.01145235962449211, 1e-12);
  EXPECT_NEAR(mdftest::chiSquarePValue(3000.0, 3000), 0.4965664388396513, 1e-12);
}

// Pooling: the small cells are merged until they reach the minimum expected count.
TEST(ChiSquarePValue, PoolsCellsWithSmallExpectedCounts) {
  const std::vector<double> expected = {1, 1, 1, 1, 1, 100, 100};
  const std::vector<double> observed = {0, 2, 1, 1, 1, 110, 90};
  const mdftest::ChiSquareResult r = mdftest::chiSquareTest(observed, expected);
  // The five cells of 1 become one of 5 (observed 5); then 100 and 100: 3 cells, dof 2.
  EXPECT_EQ(r.dof, 2);
  EXPECT_NEAR(r.statistic, 0.0 + 1.0 + 1.0, 1e-12);
}

}  // namespace
