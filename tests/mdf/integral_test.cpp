// Integrals of the MDF variants over solid angle (MATH.md sections 2, 3, 5, 6, 11).
//
// The densities (aniso, frame, mdf-jacobian, mobius) must integrate to 1; the two
// variants that are not densities (mdf, nmap) are integrated and their values checked
// against what can be derived or what MATH.md section 5 states; gltf-aniso (GGX in the
// extension's frame) must integrate to 1 / ñ.z projected on ñ (MATH.md section 11).
//
// Quadrature (test_support.h): polar coordinates about the peak of the lobe on the disk
// of the hemisphere it lives on, with geometric panels towards the peak and adaptive
// Gauss–Kronrod on both coordinates. It never calls the warps, so the push-forward
// densities are integrated over q as they are evaluated, not pulled back through T.
// Its accuracy is checked first on integrals known in closed form, and by comparing two
// settings of the quadrature on every lobe: each value below is good to ~1e-8 or better,
// far inside the 1e-3 the densities must meet.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "mdf/variants.h"
#include "test_support.h"

namespace {

using mdf::Lobe;
using mdf::Tilt;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;

mdftest::DiskQuadOptions standardOptions() {
  mdftest::DiskQuadOptions o;
  o.absTol = o.relTol = 1e-8;
  o.innerRel = 1e-9;
  o.anglePanels = 32;
  o.radialPanels = 24;
  return o;
}

using mdftest::tiltAt;

// ∫ f dω over ñ's hemisphere in polar coordinates about the geometric normal z, where
// gltf-aniso's lobe in the extension's frame peaks (MATH.md section 11).
template <class F>
mdftest::QuadEstimate integrateGltfDomain(const F& f, const Tilt<double>& tilt,
                                          const mdftest::DiskQuadOptions& o) {
  const mdftest::Basis basis(tilt.normal());
  return mdftest::integrateDisk(
      f, Vec2<double>(basis.e1.z, basis.e2.z), mdf::sqr(basis.m.z),
      [&](Vec2<double> q, double z) { return q.x * basis.e1 + q.y * basis.e2 + z * basis.m; }, o);
}

// ∫ D̃ dω of variant v over the hemisphere it is defined on: the base hemisphere about Δ
// for the warped variants, ñ's hemisphere about ñ for frame and nmap, the base hemisphere
// about the pole for aniso. nmap's exponent jumps across the base pole (φ_h is undefined
// there, unless e_x = e_y), so the quadrature is told where the pole lies.
mdftest::QuadEstimate integrateVariant(Variant v, Lobe<double> lobe, const Tilt<double>& tilt,
                                       mdftest::DiskQuadOptions o = standardOptions()) {
  auto f = [&](Vec3<double> h) { return mdf::deformedMdf(v, lobe, tilt, h); };
  switch (v) {
    case Variant::Aniso:
      return mdftest::integrateBaseHemisphere(f, Vec2<double>(0, 0), 1.0, o);
    case Variant::Frame:
      return mdftest::integrateHemisphereAbout(f, tilt.normal(), o);
    case Variant::GltfAniso:
      return integrateGltfDomain(f, tilt, o);
    case Variant::Nmap: {
      if (lobe.ex == lobe.ey) return mdftest::integrateHemisphereAbout(f, tilt.normal(), o);
      const mdftest::Basis basis(tilt.normal());
      const Vec3<double> pole(0, 0, 1);
      const double px = glm::dot(pole, basis.e1), py = glm::dot(pole, basis.e2);
      o.kinkRho = std::hypot(px, py);
      o.kinkPsi = std::atan2(py, px);
      return mdftest::integrateHemisphereAbout(f, tilt.normal(), o);
    }
    case Variant::Mdf:
    case Variant::MdfJacobian:
    case Variant::Mobius:
      return mdftest::integrateBaseHemisphere(f, tilt.delta, tilt.c, o);
  }
  return {};
}

std::string describe(Variant v, Lobe<double> lobe, const Tilt<double>& tilt) {
  std::ostringstream s;
  s << mdf::variantName(v) << " ex=" << lobe.ex << " ey=" << lobe.ey << " Δ=(" << tilt.delta.x
    << "," << tilt.delta.y << ")";
  return s.str();
}

// --- The quadrature itself, on integrals known in closed form. ---------------------------

TEST(Quadrature, ReproducesClosedFormIntegrals) {
  const auto o = standardOptions();
  // Solid angle of a hemisphere, about its pole and about an off-centre point.
  auto one = [](Vec3<double>) { return 1.0; };
  EXPECT_NEAR(mdftest::integrateBaseHemisphere(one, {0, 0}, 1.0, o).value, 2 * kPi, 1e-10);
  const Tilt<double> t = tiltAt(0.95, 200);
  EXPECT_NEAR(mdftest::integrateBaseHemisphere(one, t.delta, t.c, o).value, 2 * kPi, 1e-10);
  // Projected solid angle ∫ h.z dω = π, about an off-centre point.
  auto cosine = [](Vec3<double> h) { return h.z; };
  EXPECT_NEAR(mdftest::integrateBaseHemisphere(cosine, t.delta, t.c, o).value, kPi, 1e-10);
  // A Phong lobe (e + 1)/(2π) (h·m)^e about a tilted axis m, over m's hemisphere, with e up
  // to 1e6: normalised to 1.
  for (double e : {1.0, 100.0, 1e4, 1e6}) {
    const Vec3<double> m = glm::normalize(Vec3<double>(0.6, -0.7, 0.3));
    auto phong = [&](Vec3<double> h) {
      return (e + 1) / (2 * kPi) * std::pow(std::max(0.0, glm::dot(h, m)), e);
    };
    EXPECT_NEAR(mdftest::integrateHemisphereAbout(phong, m, o).value, 1.0, 1e-8) << "e=" << e;
  }
  // The rim, where dω = dq / z is singular: ∫ z dω over the base hemisphere is the area
  // of the disk, π, also about a point 1e-7 from the rim.
  const Tilt<double> nearRim = tiltAt(1 - 1e-7, 10);
  EXPECT_NEAR(mdftest::integrateBaseHemisphere(cosine, nearRim.delta, nearRim.c, o).value, kPi,
              1e-9);
}

// --- The densities: ∫ D̃ dω = 1. ------------------------------------------------------------

// Lobes from the uniform one to very narrow and anisotropic ones (MATH.md section 8).
const std::vector<Lobe<double>> kDensityLobes = {{0, 0},    {10, 10},  {200, 10},
                                                 {1e4, 10}, {10, 1e4}, {1e4, 1e4}};
// Tilts up to |Δ| = 0.95 in several directions.
const std::vector<std::pair<double, double>> kDensityTilts = {{0, 0},    {0.3, 0},  {0.5, 30},
                                                              {0.8, 90}, {0.95, 0}, {0.95, 225}};

class DensityIntegral : public ::testing::TestWithParam<Variant> {};

TEST_P(DensityIntegral, IsOneWithin1e3) {
  const Variant v = GetParam();
  double worst = 0;
  for (const Lobe<double>& lobe : kDensityLobes)
    for (auto [r, deg] : kDensityTilts) {
      const Tilt<double> tilt = tiltAt(r, deg);
      const mdftest::QuadEstimate q = integrateVariant(v, lobe, tilt);
      worst = std::max(worst, std::abs(q.value - 1));
      EXPECT_NEAR(q.value, 1.0, 1e-3) << describe(v, lobe, tilt);
      // The quadrature is far better than the bound: a deviation of 1e-6 would be a real
      // defect of the density (a Jacobian factor off by that much somewhere), not noise.
      EXPECT_NEAR(q.value, 1.0, 1e-6) << describe(v, lobe, tilt);
      std::cout << std::setprecision(10) << "integral " << describe(v, lobe, tilt) << " = "
                << q.value << "\n";
      if (v == Variant::Aniso) break;  // aniso does not depend on the tilt
    }
  std::cout << "measured: worst |∫ D dω - 1| for " << mdf::variantName(v) << " = " << worst << "\n";
  RecordProperty("worst_deviation", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Densities, DensityIntegral,
                         ::testing::Values(Variant::Aniso, Variant::Frame, Variant::MdfJacobian,
                                           Variant::Mobius),
                         [](const ::testing::TestParamInfo<Variant>& p) {
                           std::string n(mdf::variantName(p.param));
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The base MDF at the extremes of MATH.md section 8: exponents 0 to 1e6, ratios to 1e4.
TEST(DensityIntegral, AnisoAtExtremeExponents) {
  for (Lobe<double> lobe : {Lobe<double>{0, 1}, Lobe<double>{1e6, 1e6}, Lobe<double>{1e6, 100},
                            Lobe<double>{1e4, 1}, Lobe<double>{0.5, 0}}) {
    const double value = integrateVariant(Variant::Aniso, lobe, Tilt<double>{}).value;
    EXPECT_NEAR(value, 1.0, 1e-6) << "ex=" << lobe.ex << " ey=" << lobe.ey;
  }
}

// Two settings of the quadrature agree on the hardest lobes: the values above are not an
// artefact of one grid.
TEST(DensityIntegral, QuadratureIsConverged) {
  mdftest::DiskQuadOptions fine = standardOptions();
  fine.absTol = fine.relTol = 1e-11;
  fine.innerRel = 1e-12;
  fine.anglePanels = 96;
  fine.radialPanels = 32;
  for (Variant v : {Variant::MdfJacobian, Variant::Mobius, Variant::Mdf}) {
    const Lobe<double> lobe{1e4, 10};
    const Tilt<double> tilt = tiltAt(0.95, 0);
    const double coarse = integrateVariant(v, lobe, tilt).value;
    const double refined = integrateVariant(v, lobe, tilt, fine).value;
    EXPECT_NEAR(coarse, refined, 1e-8) << describe(v, lobe, tilt);
  }
}

// --- mdf: D(T⁻¹(h)) is not a density. -------------------------------------------------------
//
// Pulled back to p, ∫ D(T⁻¹(q)) dω_q = ∫ D(p) det J_T(p) (p.z / q.z) dω_p. For a narrow
// lobe p ≈ 0, q ≈ Δ, the mean of det over directions is 1 and q.z → ñ.z: the integral tends
// to 1/ñ.z = 1/sqrt(1 - |Δ|²) (1.048, 1.155, 1.667 at |Δ| = 0.3, 0.5, 0.8). For the
// uniform lobe it is exactly 1. Between the two it rises with the exponents.
//
// MATH.md section 5 says "about 2% at |Δ| = 0.3, 6–9% at 0.5 and 20–30% at 0.8 (e_x, e_y
// between 10 and 200)". Computed over that whole range (16 lobes, directions 0°, 45°, 90°),
// the growth spans 1.7–3.7% at 0.3, 4.9–11.4% at 0.5 and 15.7–42% at 0.8: the stated figures
// hold for isotropic lobes with e from about 20 to 50 (e = 20: 2.2%, 6.6%, 21.6%; e = 50:
// 2.9%, 8.7%, 30.0%), not for the whole range. Both are asserted below.

struct MdfGrowth {
  double r;             // |Δ|
  double lo, hi;        // the range of ∫ - 1 for e_x, e_y in [10, 200]
  double docLo, docHi;  // MATH.md's figure, for isotropic e in [20, 50]
};
const std::vector<MdfGrowth> kMdfGrowth = {
    {0.3, 0.015, 0.040, 0.015, 0.030},  // "about 2%"
    {0.5, 0.045, 0.120, 0.060, 0.090},  // "6–9%"
    {0.8, 0.150, 0.430, 0.200, 0.300},  // "20–30%"
};

TEST(MdfIntegral, GrowsWithTiltWithinTheMeasuredRange) {
  const std::vector<Lobe<double>> lobes = {{10, 10}, {200, 200}, {10, 200}, {200, 10}, {50, 50}};
  double lo[3] = {1, 1, 1}, hi[3] = {0, 0, 0};
  for (const Lobe<double>& lobe : lobes)
    for (double deg : {0.0, 45.0, 90.0}) {
      double previous = 1;
      for (size_t k = 0; k < kMdfGrowth.size(); ++k) {
        const Tilt<double> tilt = tiltAt(kMdfGrowth[k].r, deg);
        const double value = integrateVariant(Variant::Mdf, lobe, tilt).value;
        const double growth = value - 1;
        lo[k] = std::min(lo[k], growth);
        hi[k] = std::max(hi[k], growth);
        std::cout << std::setprecision(6) << "integral " << describe(Variant::Mdf, lobe, tilt)
                  << " = " << value << "\n";
        EXPECT_GE(growth, kMdfGrowth[k].lo) << describe(Variant::Mdf, lobe, tilt);
        EXPECT_LE(growth, kMdfGrowth[k].hi) << describe(Variant::Mdf, lobe, tilt);
        EXPECT_GT(value, previous) << "grows with |Δ|: " << describe(Variant::Mdf, lobe, tilt);
        EXPECT_LT(value, 1 / std::sqrt(tilt.c)) << "below the narrow-lobe limit 1/ñ.z";
        previous = value;
      }
    }
  for (size_t k = 0; k < kMdfGrowth.size(); ++k)
    std::cout << "measured: mdf growth at |Δ| = " << kMdfGrowth[k].r << ": " << 100 * lo[k]
              << "% to " << 100 * hi[k] << "%\n";
}

TEST(MdfIntegral, MatchesMathMdForMidRangeIsotropicLobes) {
  for (double e : {20.0, 50.0})
    for (const MdfGrowth& g : kMdfGrowth) {
      const Tilt<double> tilt = tiltAt(g.r, 30);
      const double growth = integrateVariant(Variant::Mdf, {e, e}, tilt).value - 1;
      EXPECT_GE(growth, g.docLo) << "e=" << e << " |Δ|=" << g.r;
      EXPECT_LE(growth, g.docHi) << "e=" << e << " |Δ|=" << g.r;
    }
}

TEST(MdfIntegral, RisesWithTheExponentTowardsOneOverNz) {
  const Tilt<double> tilt = tiltAt(0.8, 60);
  // The uniform lobe is not deformed at all: D is constant.
  EXPECT_NEAR(integrateVariant(Variant::Mdf, {0, 0}, tilt).value, 1.0, 1e-9);
  double previous = 1;
  for (double e : {1.0, 10.0, 100.0, 1e4, 1e6}) {
    const double value = integrateVariant(Variant::Mdf, {e, e}, tilt).value;
    EXPECT_GT(value, previous) << "e=" << e;
    previous = value;
  }
  // e = 1e6: within 0.5% of the narrow-lobe limit (0.34% measured).
  EXPECT_NEAR(previous, 1 / std::sqrt(tilt.c), 5e-3 / std::sqrt(tilt.c));
}

// --- nmap: N · (h·ñ)^(e_x cos²φ_h + e_y sin²φ_h), φ_h in the base frame. -------------------
//
// With e_x = e_y it is the base lobe rotated onto ñ: a density for every tilt. Otherwise
// the exponent e(φ_h) lies between e_min and e_max, so the integral lies between
// N·2π/(e_max + 1) and N·2π/(e_min + 1), i.e. within sqrt((e_min + 1)/(e_max + 1))^±1, and a
// narrow lobe about ñ sees e(φ_Δ) all over: the integral tends to
// sqrt((e_x + 1)(e_y + 1)) / (e(φ_Δ) + 1) as |Δ| grows. It is 1 at Δ = 0.

TEST(NmapIntegral, IsOneForIsotropicLobesAtEveryTilt) {
  for (double e : {1.0, 100.0, 1e4})
    for (auto [r, deg] : kDensityTilts) {
      const Tilt<double> tilt = tiltAt(r, deg);
      EXPECT_NEAR(integrateVariant(Variant::Nmap, {e, e}, tilt).value, 1.0, 1e-6)
          << describe(Variant::Nmap, {e, e}, tilt);
    }
}

TEST(NmapIntegral, AnisotropicLobeMovesMonotonicallyTowardsTheNarrowLobeLimit) {
  for (Lobe<double> lobe : {Lobe<double>{200, 10}, Lobe<double>{1e4, 10}}) {
    const double n = std::sqrt((lobe.ex + 1) * (lobe.ey + 1));
    const double lower = std::sqrt((lobe.ey + 1) / (lobe.ex + 1));
    EXPECT_NEAR(integrateVariant(Variant::Nmap, lobe, Tilt<double>{}).value, 1.0, 1e-6);
    // Along t (φ_Δ = 0): the exponent seen is e_x, the integral falls towards
    // N/(e_x + 1); along b it rises towards N/(e_y + 1).
    for (double deg : {0.0, 90.0}) {
      const double limit = n / ((deg == 0 ? lobe.ex : lobe.ey) + 1);
      double previous = 1;
      for (double r : {0.1, 0.3, 0.5, 0.8, 0.95}) {
        const Tilt<double> tilt = tiltAt(r, deg);
        const double value = integrateVariant(Variant::Nmap, lobe, tilt).value;
        std::cout << std::setprecision(6) << "integral " << describe(Variant::Nmap, lobe, tilt)
                  << " = " << value << " (narrow-lobe limit " << limit << ")\n";
        EXPECT_GE(value, lower * (1 - 1e-6));
        EXPECT_LE(value, (1 / lower) * (1 + 1e-6));
        if (deg == 0) {
          EXPECT_LT(value, previous) << describe(Variant::Nmap, lobe, tilt);
        } else {
          EXPECT_GT(value, previous) << describe(Variant::Nmap, lobe, tilt);
        }
        previous = value;
      }
      // At |Δ| = 0.95 the lobe about ñ is far from the pole: along t the limit is reached
      // to 2% (1.1% for e_y = 10 around e_x = 200, 0.02% around 1e4); along b, where the
      // wide e_y lobe still reaches round the pole, the integral stays below it.
      if (deg == 0) {
        EXPECT_NEAR(previous, limit, 2e-2 * limit);
      } else {
        EXPECT_LT(previous, limit);
      }
    }
  }
}

// gltf-aniso in the extension's frame (MATH.md section 11): D = 1 / (π a |A h|⁴) with A's
// rows t / α_t, b / α_b, ñ, so that ∫ D (c·h) dω = (A⁻ᵀ c).z / (a det A) for any c: the
// projected integral ∫ D (ñ·h) dω is 1 / ñ.z and the mean normal ∫ D h dω is z / ñ.z²,
// on every tilt and lobe, its rough end (α = 1) and its sharp one included. At Δ = 0 the
// first is GGX's normalisation, 1.
TEST(GltfAnisoIntegral, ProjectedIsOneOverNzWithin1e6) {
  double worst = 0;
  for (const Lobe<double>& lobe :
       {Lobe<double>{10, 10}, Lobe<double>{200, 10}, Lobe<double>{1e4, 10}, Lobe<double>{3, 50},
        Lobe<double>{0, 1e3}})
    for (auto [r, deg] : kDensityTilts) {
      const Tilt<double> tilt = tiltAt(r, deg);
      const Vec3<double> n = tilt.normal();
      const auto o = standardOptions();
      const auto d = [&](Vec3<double> h) {
        return mdf::deformedMdf(Variant::GltfAniso, lobe, tilt, h);
      };
      const double projected =
          integrateGltfDomain([&](Vec3<double> h) { return d(h) * glm::dot(h, n); }, tilt, o).value;
      Vec3<double> mean;
      for (int k = 0; k < 3; ++k)
        mean[k] = integrateGltfDomain([&](Vec3<double> h) { return d(h) * h[k]; }, tilt, o).value;
      const double nz2 = tilt.c;
      std::cout << std::setprecision(10) << "integral " << describe(Variant::GltfAniso, lobe, tilt)
                << ": projected " << projected << " (1/ñ.z = " << 1 / tilt.nz << "), mean normal ("
                << mean.x << ", " << mean.y << ", " << mean.z << ")\n";
      EXPECT_NEAR(projected * tilt.nz, 1.0, 1e-6) << describe(Variant::GltfAniso, lobe, tilt);
      EXPECT_NEAR(mean.x * nz2, 0.0, 1e-6) << describe(Variant::GltfAniso, lobe, tilt);
      EXPECT_NEAR(mean.y * nz2, 0.0, 1e-6) << describe(Variant::GltfAniso, lobe, tilt);
      EXPECT_NEAR(mean.z * nz2, 1.0, 1e-6) << describe(Variant::GltfAniso, lobe, tilt);
      worst = std::max(worst, std::abs(projected * tilt.nz - 1));
    }
  std::cout << "measured: worst |ñ.z ∫ D ñ·h dω - 1| for gltf-aniso = " << worst << "\n";
}

}  // namespace
