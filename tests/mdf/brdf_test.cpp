// The Ashikhmin–Shirley specular BRDF of brdf.h (MATH.md section 2) for every variant,
// and glTF's F · V · D for gltf-aniso (MATH.md section 11): reciprocity, the white
// furnace, the horizon, and gltf-aniso at zero anisotropy against isotropic GGX.
//
// White furnace: with F0 = 1 (F ≡ 1), W(v) = ∫ f_s(l, v) (ñ·l) dω_l. Changing variables
// to the half vector (l = 2 (v·h) h - v, dω_l = 4 (v·h) dω_h) gives
//   W(v) = ∫ D(h) · (ñ·l) / max(ñ·l, ñ·v) dω_h over the h with v·h > 0 and ñ·l > 0,
// so W <= ∫ D dω: at most 1 for the densities, at most the MDF integral for mdf and nmap.
// W is computed both ways, directly over l and over h from the BRDF, and the two must
// agree: that checks the 1/(4 (h·k)) of the BRDF, which the bound alone would not.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "mdf/brdf.h"
#include "mdf/metals.h"
#include "test_support.h"

namespace {

using mdf::Lobe;
using mdf::Material;
using mdf::Tilt;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;

using mdftest::tiltAt;

// A direction at polar angle θ (degrees) from ñ, azimuth φ in a basis about ñ.
Vec3<double> aboutNormal(const Tilt<double>& tilt, double thetaDeg, double phiDeg) {
  return mdftest::Basis(tilt.normal()).dir(thetaDeg * kPi / 180, phiDeg * kPi / 180);
}

mdftest::DiskQuadOptions furnaceOptions() {
  mdftest::DiskQuadOptions o;
  o.absTol = o.relTol = 1e-8;
  o.innerRel = 1e-9;
  o.anglePanels = 32;
  o.radialPanels = 24;
  return o;
}

// ∫ g(h) dω_h over the domain of variant v's MDF, as in integral_test.cpp (nmap with the
// base pole, where its exponent jumps, marked for the quadrature).
template <class F>
double integrateOverMdfDomain(Variant v, Lobe<double> lobe, const Tilt<double>& tilt, const F& g) {
  auto o = furnaceOptions();
  switch (v) {
    case Variant::Aniso:
      return mdftest::integrateBaseHemisphere(g, {0, 0}, 1.0, o).value;
    case Variant::Nmap:
      if (lobe.ex != lobe.ey) {
        const mdftest::Basis basis(tilt.normal());
        const double px = basis.e1.z, py = basis.e2.z;  // the pole (0, 0, 1) in that basis
        o.kinkRho = std::hypot(px, py);
        o.kinkPsi = std::atan2(py, px);
      }
      return mdftest::integrateHemisphereAbout(g, tilt.normal(), o).value;
    case Variant::Frame:
      return mdftest::integrateHemisphereAbout(g, tilt.normal(), o).value;
    case Variant::GltfAniso: {
      // Over ñ's hemisphere, about the geometric normal z, where the lobe of the
      // extension's frame peaks (MATH.md section 11).
      const mdftest::Basis basis(tilt.normal());
      return mdftest::integrateDisk(
                 g, Vec2<double>(basis.e1.z, basis.e2.z), mdf::sqr(basis.m.z),
                 [&](Vec2<double> q, double z) {
                   return q.x * basis.e1 + q.y * basis.e2 + z * basis.m;
                 },
                 o)
          .value;
    }
    default:
      return mdftest::integrateBaseHemisphere(g, tilt.delta, tilt.c, o).value;
  }
}

struct Furnace {
  double viaHalfVector = 0;  // ∫ f (ñ·l) 4 (v·h) dω_h, f from specularBrdf
  double direct = -1;  // ∫ f (ñ·l) dω_l, when the mirror direction is well above ñ's horizon
  double mdfIntegral = 0;  // ∫ D dω_h over the same domain
  double visibleBound = 0;  // gltf-aniso: ∫ D (v·h)⁺ dω_h / (ñ·v), the bound of V <= 1/(4 ñ·l ñ·v)
};

Furnace whiteFurnace(Variant v, Lobe<double> lobe, const Tilt<double>& tilt, Vec3<double> view,
                     bool direct) {
  const Material<double> m{v, lobe, Vec3<double>(1)};
  const Vec3<double> n = tilt.normal();
  Furnace out;
  out.viaHalfVector = integrateOverMdfDomain(v, lobe, tilt, [&](Vec3<double> h) {
    const double vh = glm::dot(view, h);
    if (!(vh > 0)) return 0.0;
    const Vec3<double> l = 2 * vh * h - view;
    return mdf::specularBrdf(m, tilt, l, view).x * glm::dot(n, l) * 4 * vh;
  });
  // 1 for the densities (integral_test.cpp checks it to 1e-6).
  out.mdfIntegral =
      mdf::isDensity(v) ? 1.0 : integrateOverMdfDomain(v, lobe, tilt, [&](Vec3<double> h) {
        return mdf::deformedMdf(v, lobe, tilt, h);
      });
  if (v == Variant::GltfAniso)
    out.visibleBound = integrateOverMdfDomain(v, lobe, tilt,
                                              [&](Vec3<double> h) {
                                                return mdf::deformedMdf(v, lobe, tilt, h) *
                                                       std::max(glm::dot(view, h), 0.0);
                                              }) /
                       glm::dot(n, view);
  if (direct) {
    // Over ñ's hemisphere of l, in polar coordinates about the mirror direction of the
    // lobe's axis (where the BRDF lobe peaks).
    // gltf-aniso's lobe peaks about z (the extension's frame), like aniso's.
    const Vec3<double> axis =
        v == Variant::Aniso || v == Variant::GltfAniso ? Vec3<double>(0, 0, 1) : n;
    const Vec3<double> mirror = 2 * glm::dot(view, axis) * axis - view;
    const mdftest::Basis basis(n);
    const Vec2<double> centre(glm::dot(mirror, basis.e1), glm::dot(mirror, basis.e2));
    const double c = mdf::sqr(glm::dot(mirror, n));
    out.direct =
        mdftest::integrateDisk(
            [&](Vec3<double> l) { return mdf::specularBrdf(m, tilt, l, view).x * glm::dot(n, l); },
            centre, c,
            [&](Vec2<double> q, double z) { return q.x * basis.e1 + q.y * basis.e2 + z * basis.m; },
            furnaceOptions())
            .value;
  }
  return out;
}

std::string describe(Variant v, Lobe<double> lobe, const Tilt<double>& tilt, double thetaV) {
  std::ostringstream s;
  s << mdf::variantName(v) << " ex=" << lobe.ex << " ey=" << lobe.ey << " Δ=(" << tilt.delta.x
    << "," << tilt.delta.y << ") θv=" << thetaV;
  return s.str();
}

const std::vector<Lobe<double>> kFurnaceLobes = {{10, 10}, {100, 20}, {1e4, 10}};
const std::vector<std::pair<double, double>> kFurnaceTilts = {{0, 0}, {0.5, 30}, {0.8, 120}};
const std::vector<double> kViewAngles = {0, 45, 80};

class WhiteFurnace : public ::testing::TestWithParam<Variant> {};

TEST_P(WhiteFurnace, StaysBelowTheMdfIntegral) {
  const Variant v = GetParam();
  double worst = 0;
  for (const Lobe<double>& lobe : kFurnaceLobes)
    for (auto [r, deg] : kFurnaceTilts)
      for (double thetaV : kViewAngles) {
        // At Δ = 0 every Ashikhmin–Shirley variant is the base lobe: aniso covers it, the
        // others repeat only the case with a closed form (below). gltf-aniso is GGX: all.
        const bool ggx = v == Variant::GltfAniso;
        if (r == 0 && v != Variant::Aniso && !ggx && !(thetaV == 0 && lobe.ex == lobe.ey)) continue;
        const Tilt<double> tilt = tiltAt(r, deg);
        const Vec3<double> view = aboutNormal(tilt, thetaV, 30);
        // The direct integral where the mirror direction of the lobe axis is well above
        // ñ's horizon (aniso's axis is the base pole, not ñ) and the lobe not too narrow
        // for a quadrature about a point that is not its exact peak.
        const bool direct = lobe.ex <= 100 && (v != Variant::Aniso || r == 0) && thetaV < 80;
        const Furnace f = whiteFurnace(v, lobe, tilt, view, direct);
        const std::string what = describe(v, lobe, tilt, thetaV);
        std::cout << std::setprecision(7) << "furnace " << what << ": W = " << f.viaHalfVector
                  << " (direct " << f.direct << "), ∫D = " << f.mdfIntegral
                  << ", W/∫D = " << f.viaHalfVector / f.mdfIntegral << "\n";
        // The exact inequality W <= ∫ D dω, with the quadrature's 1e-6 as the margin
        // (gltf-aniso on a tilt: its V does not give it, below).
        if (!ggx || r == 0) {
          EXPECT_LE(f.viaHalfVector, f.mdfIntegral * (1 + 1e-6)) << what;
        }
        if (mdf::isDensity(v)) {
          EXPECT_LE(f.viaHalfVector, 1.01) << what;
        }
        // GGX with Smith's height-correlated V in an orthonormal frame (Δ = 0, where the
        // extension's frame is one): W <= ∫ D G1(v) (v·h)⁺ / (ñ·v) dω = 1 (the visible
        // normals' density), with the quadrature's 1e-6 as the margin (measured: 0.31 to
        // 0.91, single scattering alone). On a tilt the extension's frame is not about ñ
        // and W is not bounded by 1 (MATH.md section 11); V <= 1 / (4 ñ·l ñ·v) bounds it
        // by ∫ D (v·h)⁺ dω / (ñ·v).
        if (ggx) {
          if (r == 0) {
            EXPECT_LE(f.viaHalfVector, 1 + 1e-6) << what;
          }
          EXPECT_LE(f.viaHalfVector, f.visibleBound * (1 + 1e-6)) << what;
          std::cout << "  bound ∫D (v·h)⁺/(ñ·v) = " << f.visibleBound << "\n";
        }
        // Not vacuous. At Δ = 0 every variant is the base lobe, and at normal incidence
        // W = ∫ D(h) (2 (h·ñ)² - 1) dω over 2 (h·ñ)² > 1, which for the isotropic lobe is
        // (e + 1) [2 (1 - a^(e+3)) / (e + 3) - (1 - a^(e+1)) / (e + 1)], a = 1/√2.
        if (r == 0 && thetaV == 0 && lobe.ex == lobe.ey && !ggx) {
          const double e = lobe.ex, a = std::sqrt(0.5);
          const double closed = (e + 1) * (2 * (1 - std::pow(a, e + 3)) / (e + 3) -
                                           (1 - std::pow(a, e + 1)) / (e + 1));
          EXPECT_NEAR(f.viaHalfVector, closed, 1e-7) << what;
        }
        // Elsewhere at least a tenth of the lobe reflects above ñ's horizon (the least
        // measured: 0.18 of ∫D, nmap at θv = 80°), except aniso on a tilt, whose lobe stays
        // at the pole while the cosines follow ñ.
        // gltf-aniso on a tilt is bounded above; its lobe about z may reflect mostly below
        // ñ's horizon (measured: W = 0.015 at Δ = 0.5, θv = 80°).
        if ((v != Variant::Aniso || r == 0) && (!ggx || r == 0)) {
          EXPECT_GE(f.viaHalfVector, 0.1 * f.mdfIntegral) << what;
        }
        if (direct) {
          EXPECT_NEAR(f.direct, f.viaHalfVector, 1e-6) << what;
        }
        worst = std::max(worst, f.viaHalfVector / (mdf::isDensity(v) ? 1.0 : f.mdfIntegral));
      }
  std::cout << "measured: largest furnace value (over ∫D for mdf, nmap) for " << mdf::variantName(v)
            << " = " << worst << "\n";
  RecordProperty("largest_furnace_ratio", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(AllVariants, WhiteFurnace, ::testing::ValuesIn(mdf::kAllVariants),
                         [](const ::testing::TestParamInfo<Variant>& p) {
                           std::string n(mdf::variantName(p.param));
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// In the extension's frame a narrow lobe stays about z while the cosines follow ñ, and the
// white furnace exceeds 1 (MATH.md section 11): seen along ñ, W tends to
// (v·z) / ((ñ·v) ñ.z²) = 1 / ñ.z as the lobe narrows (the mirror of ñ about z above ñ's
// horizon, V -> 1 / (4 ñ·l ñ·v)). Frame-orthogonal GGX would give W <= 1.
TEST(GltfAniso, FurnaceOfANarrowLobeOnATiltIsOneOverNz) {
  const Tilt<double> tilt = tiltAt(0.5, 30);
  const Furnace f = whiteFurnace(Variant::GltfAniso, {1e4, 1e4}, tilt, tilt.normal(), false);
  std::cout << "measured: gltf-aniso e = 1e4, Δ = 0.5, v = ñ: W = " << f.viaHalfVector
            << ", 1 / ñ.z = " << 1 / tilt.nz << ", bound " << f.visibleBound << "\n";
  EXPECT_GT(f.viaHalfVector, 1.1);
  EXPECT_NEAR(f.viaHalfVector * tilt.nz, 1.0, 0.01);
  EXPECT_LE(f.viaHalfVector, f.visibleBound * (1 + 1e-6));
}

template <class T>
class BrdfTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BrdfTest, Precisions);

// f(l, v) = f(v, l) for every variant and metal, over random pairs of directions of ñ's
// hemisphere including grazing ones. Exact in real arithmetic; the two evaluations differ
// only in the rounding of h·l against h·v.
TYPED_TEST(BrdfTest, IsReciprocal) {
  using T = TypeParam;
  // The rounding of h·l against h·v is divided by h·k, small at grazing pairs: 1.3e-5
  // measured in float, 1e-13 in double.
  const double tol = std::is_same_v<T, float> ? 1e-4 : 1e-12;
  mdftest::Rng rng(21);
  double worst = 0;
  for (Variant v : mdf::kAllVariants)
    for (auto [r, deg] : {std::pair{0.0, 0.0}, std::pair{0.6, 200.0}, std::pair{0.95, 45.0}}) {
      const Tilt<double> td = tiltAt(r, deg);
      const Tilt<T> tilt = Tilt<T>::fromDelta(mdftest::toPrecision<T>(td.delta));
      const mdftest::Basis basis(td.normal());
      for (const mdf::MetalPreset& metal : mdf::kMetalPresets) {
        const Material<T> m{
            v, {T(50), T(8)}, Vec3<T>(T(metal.f0[0]), T(metal.f0[1]), T(metal.f0[2]))};
        for (int k = 0; k < 300; ++k) {
          // θ up to 89.9°, and a few within 1e-4 rad of ñ's horizon.
          const double t1 = k % 10 == 0 ? kPi / 2 - 1e-4 : rng.uniform(0, 1.569);
          const double t2 = rng.uniform(0, 1.569);
          const Vec3<double> a = basis.dir(t1, rng.uniform(0, 2 * kPi));
          const Vec3<double> b = basis.dir(t2, rng.uniform(0, 2 * kPi));
          const Vec3<T> l = mdftest::toPrecision<T>(a), w = mdftest::toPrecision<T>(b);
          const Vec3<T> f1 = mdf::specularBrdf(m, tilt, l, w);
          const Vec3<T> f2 = mdf::specularBrdf(m, tilt, w, l);
          for (int ch = 0; ch < 3; ++ch) {
            ASSERT_TRUE(std::isfinite(double(f1[ch])));
            const double scale = std::max(double(f1[ch]), double(f2[ch]));
            const double rel = scale > 0 ? std::abs(double(f1[ch]) - double(f2[ch])) / scale : 0;
            worst = std::max(worst, rel);
            EXPECT_LE(rel, tol) << mdf::variantName(v) << " " << metal.name;
          }
        }
      }
    }
  std::cout << "measured: worst relative |f(l,v) - f(v,l)| = " << worst << "\n";
}

// l or v at or below ñ's horizon, or l = -v: the BRDF is 0, not NaN. gltf-aniso is 0 for
// l there and finite for v (it shades v below ñ's horizon, MATH.md section 11; the test
// below holds its value).
TYPED_TEST(BrdfTest, IsZeroBelowTheHorizon) {
  using T = TypeParam;
  for (Variant v : mdf::kAllVariants)
    for (auto [r, deg] : {std::pair{0.0, 0.0}, std::pair{0.7, 100.0}, std::pair{1 - 1e-7, 10.0}}) {
      const Tilt<double> td = tiltAt(r, deg);
      const Tilt<T> tilt = Tilt<T>::fromDelta(mdftest::toPrecision<T>(td.delta));
      const mdftest::Basis basis(td.normal());
      const Material<T> m{v, {T(100), T(10)}, Vec3<T>(1)};
      auto toT = [](Vec3<double> a) { return mdftest::toPrecision<T>(a); };
      const Vec3<T> up = toT(basis.dir(0.3, 1.0));
      for (double theta : {kPi / 2 + 1e-6, 2.0, kPi}) {
        const Vec3<T> below = toT(basis.dir(theta, 2.5));
        EXPECT_EQ(mdf::specularBrdf(m, tilt, below, up), Vec3<T>(0)) << mdf::variantName(v);
        const Vec3<T> f = mdf::specularBrdf(m, tilt, up, below);
        if (v != Variant::GltfAniso) {
          EXPECT_EQ(f, Vec3<T>(0)) << mdf::variantName(v);
        } else {
          for (int ch = 0; ch < 3; ++ch) {
            EXPECT_TRUE(std::isfinite(double(f[ch])));
            EXPECT_GE(f[ch], T(0));
          }
        }
      }
      EXPECT_EQ(mdf::specularBrdf(m, tilt, up, -up), Vec3<T>(0));
      // Exactly on ñ's horizon (n·l = 0 up to rounding) and exactly grazing both ways.
      const Vec3<T> grazing = toT(basis.dir(kPi / 2, 0.0));
      const Vec3<T> f = mdf::specularBrdf(m, tilt, grazing, toT(basis.dir(kPi / 2, kPi)));
      for (int ch = 0; ch < 3; ++ch) EXPECT_TRUE(std::isfinite(double(f[ch])));
    }
}

// Schlick with F0 = 1 is exactly 1 (the furnace relies on it); F is between F0 and 1 and
// rises to 1 at grazing incidence.
TEST(SchlickFresnel, IsOneForWhiteAndInterpolatesForMetals) {
  for (double c : {0.0, 1e-9, 0.3, 0.99, 1.0})
    EXPECT_EQ(mdf::schlickFresnel(Vec3<double>(1), c), Vec3<double>(1));
  for (const mdf::MetalPreset& metal : mdf::kMetalPresets) {
    const Vec3<double> f0(metal.f0[0], metal.f0[1], metal.f0[2]);
    EXPECT_EQ(mdf::schlickFresnel(f0, 1.0), f0);
    const Vec3<double> grazing = mdf::schlickFresnel(f0, 0.0);
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_DOUBLE_EQ(grazing[ch], 1.0);
      const double mid = mdf::schlickFresnel(f0, 0.5)[ch];
      EXPECT_GE(mid, f0[ch]);
      EXPECT_LE(mid, 1.0);
      EXPECT_NEAR(mid, f0[ch] + (1 - f0[ch]) / 32, 1e-15);
    }
  }
}

// gltf-aniso at zero anisotropy (e_x = e_y: strength 0) in the extension's frame (t, b in
// the geometric plane, ñ for the n·x terms; MATH.md section 11), where t·h² + b·h² =
// h.x² + h.y²: D = α² / (π (h.x² + h.y² + α² (ñ·h)²)²) and V = ½ / (ñ·l sqrt(α² (v.x² + v.y²)
// + (ñ·v)²) + ñ·v sqrt(α² (l.x² + l.y²) + (ñ·l)²)), α from the exponent (MATH.md section
// 10.2), on tilts to |Δ| = 0.95. At Δ = 0 that is glTF 2.0's isotropic GGX (the core
// specification's metallic BRDF); on a tilt GGX about ñ differs from it, and with
// e_x ≠ e_y the closed form does: the comparisons can fail.
TEST(GltfAniso, IsTheExtensionsIsotropicFormAtZeroAnisotropy) {
  mdftest::Rng rng(14);
  double worstIso = 0, mostAniso = 0, worstCore = 0, mostCoreOnTilt = 0;
  for (double e : {1.0, 3.0, 10.0, 200.0, 1e4})
    for (auto [r, deg] : {std::pair{0.0, 0.0}, std::pair{0.5, 30.0}, std::pair{0.95, 250.0}}) {
      const Tilt<double> tilt = tiltAt(r, deg);
      const Vec3<double> n = tilt.normal();
      const mdftest::Basis basis(n);
      const double a = std::min(std::sqrt(2 / (std::max(e, 1.0001) - 1)), 1.0);
      const double a2 = a * a;
      const Material<double> iso{Variant::GltfAniso, {e, e}, Vec3<double>(0.9, 0.6, 0.3)};
      const Material<double> aniso{Variant::GltfAniso, {e, 4 * e + 8}, Vec3<double>(0.9, 0.6, 0.3)};
      for (int k = 0; k < 200; ++k) {
        const Vec3<double> l = basis.dir(rng.uniform(0, 1.5), rng.uniform(0, 2 * kPi));
        const Vec3<double> v = basis.dir(rng.uniform(0, 1.5), rng.uniform(0, 2 * kPi));
        const Vec3<double> h = glm::normalize(l + v);
        const double nh = glm::dot(n, h), nl = glm::dot(n, l), nv = glm::dot(n, v);
        const auto plane = [](Vec3<double> x) { return x.x * x.x + x.y * x.y; };
        const double d = a2 / (kPi * mdf::sqr(plane(h) + a2 * nh * nh));
        const double vis = 0.5 / (nl * std::sqrt(a2 * plane(v) + nv * nv) +
                                  nv * std::sqrt(a2 * plane(l) + nl * nl));
        const Vec3<double> f = mdf::schlickFresnel(iso.f0, glm::dot(h, l)) * std::min(vis, 1.0) * d;
        // The core specification's GGX about ñ.
        const double dCore = a2 / (kPi * mdf::sqr(nh * nh * (a2 - 1) + 1));
        const double visCore = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) +
                                      nv * std::sqrt(nl * nl * (1 - a2) + a2));
        const Vec3<double> core =
            mdf::schlickFresnel(iso.f0, glm::dot(h, l)) * std::min(visCore, 1.0) * dCore;
        const Vec3<double> fi = mdf::specularBrdf(iso, tilt, l, v);
        const Vec3<double> fa = mdf::specularBrdf(aniso, tilt, l, v);
        worstIso = std::max(
            worstIso, std::abs(mdf::deformedMdf(Variant::GltfAniso, iso.lobe, tilt, h) / d - 1));
        for (int ch = 0; ch < 3; ++ch) {
          worstIso = std::max(worstIso, std::abs(fi[ch] / f[ch] - 1));
          mostAniso = std::max(mostAniso, std::abs(fa[ch] / f[ch] - 1));
          if (r == 0)
            worstCore = std::max(worstCore, std::abs(fi[ch] / core[ch] - 1));
          else
            mostCoreOnTilt = std::max(mostCoreOnTilt, std::abs(fi[ch] / core[ch] - 1));
        }
      }
    }
  std::cout << "measured: gltf-aniso at zero anisotropy against the extension's isotropic form, "
               "worst relative "
            << worstIso << "; against the core GGX at Δ = 0 " << worstCore
            << "; the core GGX about ñ on a tilt differs by up to " << mostCoreOnTilt << "\n";
  EXPECT_LE(worstIso, 1e-10);
  // The core form rounds (ñ·h)² (α² - 1) + 1 ≈ α² + sin²θ with an absolute error eps:
  // relative eps / α², 1e-12 at α = 0.014 (e = 1e4).
  EXPECT_LE(worstCore, 1e-10);
  // Not vacuous: the anisotropic lobe (e_y = 4 e_x + 8) differs by far more, and so does
  // GGX about ñ on a tilt (the frame of the extension is not ñ's).
  EXPECT_GT(mostAniso, 0.1);
  EXPECT_GT(mostCoreOnTilt, 0.1);
}

// The horizon of the extension's sample implementation (MATH.md section 11): with l above
// ñ's horizon and v below it, f_s = F · V · D with ñ·v and ñ·h clamped at 0, written out
// here from the extension's D and V in its frame (t = x, b = y for e_x < e_y); f_s is
// continuous as v crosses ñ's horizon, and a v far enough below it for ñ·h < 0 is still
// lit. A BRDF that is 0 for v below the horizon fails every comparison.
TEST(GltfAniso, ShadesAViewBelowTheHorizonWithClampedCosines) {
  const Material<double> m{Variant::GltfAniso, {10, 100}, Vec3<double>(0.9, 0.6, 0.3)};
  const auto g = mdf::GltfAnisotropy<double>::fromLobe(m.lobe);
  ASSERT_EQ(g.direction, Vec2<double>(1, 0));
  const double at = g.alphaT(), ab = g.alphaB(), a2 = at * ab;
  double worst = 0, worstStep = 0;
  int clampedH = 0;
  for (auto [r, deg] : {std::pair{0.0, 0.0}, std::pair{0.5, 30.0}, std::pair{0.9, 200.0}}) {
    const Tilt<double> tilt = tiltAt(r, deg);
    const Vec3<double> n = tilt.normal();
    for (double thetaL : {10.0, 60.0, 89.0})
      for (double thetaV : {90.5, 100.0, 135.0, 170.0})
        for (double phi : {0.0, 120.0, 250.0}) {
          const Vec3<double> l = aboutNormal(tilt, thetaL, 40);
          const Vec3<double> v = aboutNormal(tilt, thetaV, phi);
          const Vec3<double> h = glm::normalize(l + v);
          const double nl = glm::dot(n, l), nh = std::max(glm::dot(n, h), 0.0);
          if (glm::dot(n, h) < 0) ++clampedH;
          const double w2 = a2 / (mdf::sqr(ab * h.x) + mdf::sqr(at * h.y) + mdf::sqr(a2 * nh));
          const double d = a2 * w2 * w2 / kPi;
          const double vis =
              std::min(0.5 / (nl * std::hypot(at * v.x, ab * v.y)), 1.0);  // ñ·v clamped to 0
          const Vec3<double> want = mdf::schlickFresnel(m.f0, glm::dot(h, l)) * (vis * d);
          const Vec3<double> got = mdf::specularBrdf(m, tilt, l, v);
          for (int ch = 0; ch < 3; ++ch) {
            ASSERT_GT(want[ch], 0);
            worst = std::max(worst, std::abs(got[ch] / want[ch] - 1));
          }
        }
    // Continuous across ñ's horizon of v.
    for (double thetaL : {10.0, 60.0})
      for (double phi : {0.0, 120.0, 250.0}) {
        const Vec3<double> l = aboutNormal(tilt, thetaL, 40);
        const Vec3<double> above = mdf::specularBrdf(m, tilt, l, aboutNormal(tilt, 90 - 1e-6, phi));
        const Vec3<double> below = mdf::specularBrdf(m, tilt, l, aboutNormal(tilt, 90 + 1e-6, phi));
        ASSERT_GT(above.x, 0);
        worstStep = std::max(worstStep, std::abs(below.x / above.x - 1));
      }
  }
  std::cout << "measured: gltf-aniso with v below ñ's horizon against the clamped formula, worst "
               "relative "
            << worst << " (" << clampedH << " cases with ñ·h < 0); step across the horizon "
            << worstStep << "\n";
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(clampedH, 0) << "no case reaches ñ·h < 0";
  EXPECT_LE(worstStep, 1e-4);
}

// At Δ = 0 the extension's frame is the orthonormal (d, z × d, z); on a tilt t and b stay
// in the geometric plane and ñ is the tilted normal (MATH.md section 11).
TEST(GltfAniso, FrameIsTheExtensionsGeometricOne) {
  for (const Vec2<double> d : {Vec2<double>(1, 0), Vec2<double>(0, 1), Vec2<double>(0.6, -0.8)})
    for (auto [r, deg] : {std::pair{0.0, 0.0}, std::pair{0.7, 40.0}, std::pair{0.999, 200.0}}) {
      const Tilt<double> tilt = tiltAt(r, deg);
      const auto fr = mdf::GgxFrame<double>::fromTilt(tilt, d);
      EXPECT_EQ(fr.t, Vec3<double>(d.x, d.y, 0));
      EXPECT_EQ(fr.b, Vec3<double>(-d.y, d.x, 0));
      EXPECT_NEAR(glm::length(fr.n - tilt.normal()), 0.0, 1e-15);
      // b = n_geometric × t.
      EXPECT_NEAR(glm::length(fr.b - glm::cross(Vec3<double>(0, 0, 1), fr.t)), 0.0, 1e-15);
      if (r > 0) {
        EXPECT_GT(std::abs(glm::dot(fr.t, fr.n)) + std::abs(glm::dot(fr.b, fr.n)), 0.1);
      }
    }
}

// The mapping of MATH.md section 10.2 as the extension reads it back: α_t = mix(α, 1, s²)
// is the α of the rougher axis, α_b that of the smoother, the direction the rougher axis
// (across the brushing for a brushed lobe, e_x > e_y).
TEST(GltfAniso, ExtensionParametersGiveBackTheAxesAlphas) {
  for (auto [ex, ey] : {std::pair{200.0, 10.0}, std::pair{10.0, 200.0}, std::pair{1e6, 1.0},
                        std::pair{50.0, 50.0}, std::pair{2.0, 2.5}}) {
    const auto g = mdf::GltfAnisotropy<double>::fromLobe({ex, ey});
    const double ax = mdf::ggxAlphaFromAsExponent(ex), ay = mdf::ggxAlphaFromAsExponent(ey);
    EXPECT_NEAR(g.alphaT(), std::max(ax, ay), 1e-14) << ex << " " << ey;
    EXPECT_EQ(g.alphaB(), std::min(ax, ay)) << ex << " " << ey;
    EXPECT_EQ(g.direction, ax >= ay ? Vec2<double>(1, 0) : Vec2<double>(0, 1)) << ex << " " << ey;
    EXPECT_GE(g.strength, 0.0);
    EXPECT_LE(g.strength, 1.0);
  }
  EXPECT_NEAR(mdf::ggxAlphaFromAsExponent(201.0), 0.1, 1e-15);
  EXPECT_EQ(mdf::ggxAlphaFromAsExponent(3.0), 1.0);
  EXPECT_EQ(mdf::ggxAlphaFromAsExponent(0.0), 1.0);
}

}  // namespace
