// The stiff and extreme cases of MATH.md section 8 for every variant, in float and double:
// no NaN or Inf anywhere, the BRDF 0 below the horizon, the samplers finite, and the float
// path (the one the shaders mirror) against the double one within a stated bound.
//
// The float-against-double bound. Every evaluation is backward stable: the float result is
// the exact D at inputs and intermediate points moved by a few ulps. What that does to D is
// its condition number, so the bound is
//
//   |D_float / D_double - 1| <= 8 · eps_float · κ,
//   κ = 1 + |log N| + |log(D/N)|          the arithmetic of the log form, X = log N + w·L
//       + s · sqrt(e_max · (1 + |log(D/N)|))   a point of the lobe moved by s · eps: the slope
//                                          of log D there is ~ 2 sqrt(e · |log(D/N)|)
//       + e_max / z (frame, nmap) or e_max / z² (the warps)   near a horizon
//       + 2 / sqrt(β̂² + c)                 mdf-jacobian: det J_T's dependence on the
//                                          direction of q - Δ, up to 2/ñ.z next to Δ
//
// with s the stretch of the intermediate point: 0 for aniso (it takes h as given), 1 for
// frame and nmap (a rotation, a cross product), 2/det J_T for mdf and mdf-jacobian (T⁻¹),
// max(1, c/|1 - ā q|²) for mobius (M⁻¹); z the smallest height involved (q.z and p.z for
// the warps, which rebuild them from disk points: z² has an absolute error eps; h·ñ for
// frame and nmap, rotated with an absolute error eps). Compared where D_double >= 1e-10 · N
// (N the peak of the base lobe).
// Where κ is large (|Δ| -> 1 in float, e = 1e6, grazing) the bound is large too: float
// cannot do better there, and where the bound passes 0.5 the test only insists on finite
// values. The worst errors measured are printed, overall and where κ <= 1e3; the largest
// error / (eps κ) measured is 1.9.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdf/batch.h"
#include "mdf/brdf.h"
#include "mdf/sampling.h"
#include "test_support.h"

namespace {

using mdf::Lobe;
using mdf::Material;
using mdf::Tilt;
using mdf::Variant;
using mdf::Vec2;
using mdf::Vec3;

using mdftest::kPi;
constexpr double kEpsFloat = std::numeric_limits<float>::epsilon();

// Exponents 0 to 1e6, ratios e_x/e_y up to 1e6.
const std::vector<std::pair<double, double>> kStiffLobes = {
    {0, 0},     {0, 1e6},  {1e6, 0},  {0.5, 2}, {1, 1},     {10, 10},  {100, 20},
    {1e3, 1e3}, {1e4, 10}, {10, 1e4}, {1e4, 1}, {1e6, 1e6}, {1e6, 100}};

// |Δ| from 0 to 1 - 1e-7, on and off the axes.
std::vector<Vec2<double>> stiffDeltas() {
  std::vector<Vec2<double>> out{Vec2<double>(0, 0)};
  for (double r : {1e-7, 0.3, 0.8, 0.95, 0.99, 1 - 1e-4, 1 - 1e-6, 1 - 1e-7})
    for (double a : {0.0, 0.3, 0.7, kPi / 2, 2.0, 2.5, kPi, 4.4, -kPi / 4})
      out.emplace_back(r * std::cos(a), r * std::sin(a));
  return out;
}

template <class T>
Tilt<T> toTilt(Vec2<double> d) {
  Vec2<T> dt = mdftest::toPrecision<T>(d);
  while (std::hypot(dt.x, dt.y) >= T(1)) dt *= T(1) - std::numeric_limits<T>::epsilon();
  return Tilt<T>::fromDelta(dt);
}

// The tilt as a normal map delivers it: ñ stored in T, Δ = (ñ.x, ñ.y) and c = ñ.z²
// (MATH.md section 1), with ñ.z rounded from the exact sqrt((1 - r)(1 + r)). c is then
// 1 - |Δ|² only to the rounding of the stored components, which at |Δ| → 1 is a large
// part of c (the stability sweep of `mdfbake report` builds its tilts this way; mobius
// returned inf for 29 of its float points before the cap on p.z in warp.h).
template <class T>
Tilt<T> toStoredNormalTilt(Vec2<double> d) {
  const Vec2<T> dt = mdftest::toPrecision<T>(d);
  const double r = std::hypot(d.x, d.y);
  const T nz = mdftest::toPrecision<T>(Vec2<double>(std::sqrt((1 - r) * (1 + r)), 0)).x;
  return Tilt<T>{dt, nz * nz};
}

// Both constructions of every stiff tilt, in T.
template <class T>
std::vector<Tilt<T>> stiffTilts() {
  std::vector<Tilt<T>> out;
  for (Vec2<double> d : stiffDeltas()) {
    out.push_back(toTilt<T>(d));
    out.push_back(toStoredNormalTilt<T>(d));
  }
  return out;
}

// The same tilt in double, from the very same T values: Tilt<double>{Δ, c} keeps their
// (in)consistency, so float against double measures the arithmetic only.
template <class T>
Tilt<double> inDouble(const Tilt<T>& t) {
  return Tilt<double>{mdftest::toDouble(t.delta), double(t.c)};
}

template <class T>
Vec3<T> toT(Vec3<double> v) {
  return mdftest::toPrecision<T>(v);
}

// Half vectors for a tilt: the pole, over Δ and just beside it, the rim (exactly and
// within 1e-7..1e-30 of it), grazing in the direction of Δ and across, below the base
// horizon and below ñ's, and random ones.
std::vector<Vec3<double>> stiffHalfVectors(const Tilt<double>& tilt, mdftest::Rng& rng) {
  std::vector<Vec3<double>> out = {Vec3<double>(0, 0, 1), Vec3<double>(0, 0, -1)};
  const Vec2<double> d = tilt.delta;
  out.push_back(mdftest::overDisk(d));
  for (double e : {1e-30, 1e-15, 1e-7, 1e-4})
    for (double b : {0.0, 1.0, 2.5, 4.0}) {
      const Vec2<double> q = d + e * Vec2<double>(std::cos(b), std::sin(b));
      if (glm::dot(q, q) < 1) out.push_back(mdftest::overDisk(q));
    }
  for (double e : {1e-7, 1e-4, 1e-2})  // beside Δ along the axes (`mdfbake report`'s sweep)
    for (Vec2<double> q : {d + Vec2<double>(e, 0), d - Vec2<double>(0, e)})
      if (glm::dot(q, q) < 1) out.push_back(mdftest::overDisk(q));
  const double r = glm::length(d);
  const Vec2<double> u = r > 0 ? d / r : Vec2<double>(1, 0);
  for (double b : {0.0, 1e-3, kPi / 2, 2.0, kPi}) {
    const Vec2<double> dir(u.x * std::cos(b) - u.y * std::sin(b),
                           u.x * std::sin(b) + u.y * std::cos(b));
    for (double z : {0.0, 1e-30, 1e-15, 1e-7, 1e-3})
      out.push_back(glm::normalize(Vec3<double>(dir.x, dir.y, z)));
    out.push_back(glm::normalize(Vec3<double>(dir.x, dir.y, -1e-3)));  // below the base
  }
  const mdftest::Basis aboutN(tilt.normal());
  for (double phi : {0.0, 1.5, 3.0, 4.5}) {
    out.push_back(aboutN.dir(kPi / 2, phi));         // on ñ's horizon
    out.push_back(aboutN.dir(kPi / 2 + 1e-6, phi));  // just below it
  }
  for (int k = 0; k < 40; ++k) {
    const double z = rng.uniform(-0.2, 1);
    const double phi = rng.uniform(0, 2 * kPi);
    const double s = std::sqrt(1 - z * z);
    out.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
  }
  return out;
}

// Disk points on the rim as T rounds them: (cos a, sin a) in T, and the same one ulp
// outward in each component, so that |q| rounds to 1 or a little above it (the unit
// vector over q then has z = 0 and |h| > 1 by an ulp). Returned in double, exactly.
template <class T>
std::vector<Vec2<double>> rimPoints() {
  std::vector<Vec2<double>> out;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * kPi * k / 24 + 0.05;
    const Vec2<T> q = mdftest::toPrecision<T>(Vec2<double>(std::cos(a), std::sin(a)));
    out.push_back(mdftest::toDouble(q));
    const T inf = std::numeric_limits<T>::infinity();
    out.push_back(mdftest::toDouble(Vec2<T>(std::nextafter(q.x, std::copysign(inf, q.x)),
                                            std::nextafter(q.y, std::copysign(inf, q.y)))));
  }
  return out;
}

template <class T>
class Robustness : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Robustness, Precisions);

TYPED_TEST(Robustness, NoVariantReturnsNanOrInf) {
  using T = TypeParam;
  mdftest::Rng rng(31);
  size_t count = 0;
  for (const Tilt<T>& tilt : stiffTilts<T>()) {
    const Tilt<double> td = inDouble(tilt);
    const Vec2<double> d = td.delta;
    std::vector<Vec3<double>> hs = stiffHalfVectors(td, rng);
    for (Vec2<double> q : rimPoints<T>()) hs.emplace_back(q.x, q.y, 0.0);
    for (auto [ex, ey] : kStiffLobes) {
      const Lobe<T> lobe{T(ex), T(ey)};
      for (Variant v : mdf::kAllVariants)
        for (Vec3<double> hd : hs) {
          const Vec3<T> h = toT<T>(hd);
          const T value = mdf::deformedMdf(v, lobe, tilt, h);
          ASSERT_TRUE(std::isfinite(double(value)) && value >= T(0))
              << mdf::variantName(v) << " ex=" << ex << " ey=" << ey << " Δ=(" << d.x << "," << d.y
              << ") h=(" << hd.x << "," << hd.y << "," << hd.z << "): " << value;
          if (hd.z >= 0) {  // the disk-point overload, for h on the base hemisphere
            const T atDisk = mdf::deformedMdf(v, lobe, tilt, Vec2<T>(h.x, h.y));
            ASSERT_TRUE(std::isfinite(double(atDisk)) && atDisk >= T(0))
                << mdf::variantName(v) << " at the disk point of h=(" << hd.x << "," << hd.y << ","
                << hd.z << ")";
          }
          ++count;
        }
    }
  }
  EXPECT_GT(count, 100000u);
}

TYPED_TEST(Robustness, BrdfIsFiniteAndZeroBelowTheHorizon) {
  using T = TypeParam;
  for (const Tilt<T>& tilt : stiffTilts<T>()) {
    const Tilt<double> td = inDouble(tilt);
    const mdftest::Basis aboutN(glm::normalize(td.normal()));
    // Directions about ñ: normal, oblique, grazing (1e-7 above the horizon), on it, below.
    std::vector<Vec3<double>> dirs;
    for (double theta : {0.0, 1.0, kPi / 2 - 1e-7, kPi / 2, kPi / 2 + 1e-7, 2.5})
      for (double phi : {0.0, 2.0, 4.0}) dirs.push_back(aboutN.dir(theta, phi));
    for (auto [ex, ey] : kStiffLobes)
      for (Variant v : mdf::kAllVariants) {
        const Material<T> m{v, {T(ex), T(ey)}, Vec3<T>(T(0.955), T(0.638), T(0.538))};
        for (Vec3<double> l : dirs)
          for (Vec3<double> w : dirs) {
            const Vec3<T> f = mdf::specularBrdf(m, tilt, toT<T>(l), toT<T>(w));
            for (int ch = 0; ch < 3; ++ch)
              ASSERT_TRUE(std::isfinite(double(f[ch])) && f[ch] >= T(0))
                  << mdf::variantName(v) << " ex=" << ex << " ey=" << ey;
            // gltf-aniso shades a view below ñ's horizon, as the extension's sample
            // implementation does (MATH.md section 11): only l below makes it 0.
            const bool lBelow = glm::dot(l, aboutN.m) < -1e-6;
            const bool below = lBelow || (v != Variant::GltfAniso && glm::dot(w, aboutN.m) < -1e-6);
            if (below) {
              EXPECT_EQ(f, Vec3<T>(0)) << mdf::variantName(v);
            }
          }
      }
  }
}

TYPED_TEST(Robustness, SamplersStayFiniteAndUnit) {
  using T = TypeParam;
  const T one = T(1) - std::numeric_limits<T>::epsilon() / 2;  // the largest u below 1
  const std::vector<T> us = {T(0), T(1e-30), T(0.125), T(0.25), T(0.5), T(0.75), one};
  for (const Tilt<T>& tilt : stiffTilts<T>()) {
    for (auto [ex, ey] : kStiffLobes)
      for (Variant v : {Variant::Aniso, Variant::Frame, Variant::MdfJacobian, Variant::Mobius})
        for (T u1 : us)
          for (T u2 : us) {
            const std::optional<mdf::HalfVectorSample<T>> s =
                mdf::sampleMdf(v, Lobe<T>{T(ex), T(ey)}, tilt, Vec2<T>(u1, u2));
            ASSERT_TRUE(s.has_value());
            const Vec3<double> h(s->h.x, s->h.y, s->h.z);
            ASSERT_TRUE(std::isfinite(glm::length(h)) && std::isfinite(double(s->pdf)) &&
                        s->pdf >= T(0))
                << mdf::variantName(v) << " ex=" << ex << " ey=" << ey << " u=(" << u1 << "," << u2
                << ")";
            EXPECT_NEAR(glm::length(h), 1.0, 8 * std::numeric_limits<T>::epsilon());
          }
  }
  EXPECT_FALSE(mdf::sampleMdf(Variant::Nmap, Lobe<T>{}, Tilt<T>{}, Vec2<T>(0, 0)).has_value());
  EXPECT_FALSE(mdf::sampleMdf(Variant::Mdf, Lobe<T>{}, Tilt<T>{}, Vec2<T>(0, 0)).has_value());
}

// A horizontal normal (the rim of a hemispherical pit, MATH.md section 7) is a real input.
// Tilt::fromNormal((±1, 0, 0)) gave c = 0, and with it a NaN frame (ShadingFrame divides
// by sqrt(ñ.y² + c)) and divisions by c in the warps. It must give a tilt that respects
// the invariants (|Δ| < 1, c > 0, nz = sqrt(c)), no further than section 8's most extreme
// tilt |Δ| = 1 - 1e-7 from the normal, and every variant, the BRDF and the samplers must
// stay finite with it.
TYPED_TEST(Robustness, HorizontalNormalsGiveAValidTilt) {
  using T = TypeParam;
  std::vector<Vec3<double>> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  for (double a : {0.3, 2.0, 4.4}) {
    normals.emplace_back(std::cos(a), std::sin(a), 0);
    normals.emplace_back(std::cos(a), std::sin(a), 1e-30);  // horizontal after rounding
    normals.emplace_back(std::cos(a), std::sin(a), -1e-8);  // below it by rounding
    normals.emplace_back(std::cos(a) * std::sqrt(1 - 1e-8), std::sin(a) * std::sqrt(1 - 1e-8),
                         1e-4);  // steeper than section 8
  }
  const double cMin = 1 - mdf::sqr(1 - 1e-7);
  for (Vec3<double> nd : normals) {
    const Vec3<T> n = toT<T>(nd);
    const Tilt<T> tilt = Tilt<T>::fromNormal(n);
    const double r = std::hypot(double(tilt.delta.x), double(tilt.delta.y));
    SCOPED_TRACE(::testing::Message() << "n=(" << nd.x << "," << nd.y << "," << nd.z << ")");
    ASSERT_GT(tilt.c, T(0));
    ASSERT_LT(r, 1.0);
    EXPECT_NEAR(double(tilt.c), 1 - r * r, 4 * std::numeric_limits<T>::epsilon());
    EXPECT_NEAR(double(tilt.normal().z), std::sqrt(double(tilt.c)),
                2 * std::numeric_limits<T>::epsilon());
    // At most section 8's extreme tilt, in the normal's own azimuth.
    EXPECT_GE(double(tilt.c), 0.5 * cMin);
    EXPECT_LE(double(tilt.c), 2 * cMin + 4 * std::numeric_limits<T>::epsilon());
    EXPECT_NEAR(std::atan2(double(tilt.delta.y), double(tilt.delta.x)), std::atan2(nd.y, nd.x),
                1e-6);
    const mdf::ShadingFrame<T> f = mdf::ShadingFrame<T>::fromTilt(tilt);
    for (const Vec3<T>& e : {f.t, f.b, f.n})
      EXPECT_NEAR(glm::length(mdftest::toDouble(e)), 1.0, 8 * std::numeric_limits<T>::epsilon());
    EXPECT_NEAR(double(glm::dot(f.t, f.n)), 0.0, 8 * std::numeric_limits<T>::epsilon());
    mdftest::Rng rng(34);
    for (auto [ex, ey] : kStiffLobes) {
      const Lobe<T> lobe{T(ex), T(ey)};
      for (Variant v : mdf::kAllVariants) {
        for (Vec3<double> hd : stiffHalfVectors(inDouble(tilt), rng)) {
          const T value = mdf::deformedMdf(v, lobe, tilt, toT<T>(hd));
          ASSERT_TRUE(std::isfinite(double(value)) && value >= T(0))
              << mdf::variantName(v) << " ex=" << ex << " ey=" << ey << " h=(" << hd.x << ","
              << hd.y << "," << hd.z << "): " << value;
        }
        const Material<T> m{v, lobe, Vec3<T>(T(0.9))};
        const Vec3<T> f0 =
            mdf::specularBrdf(m, tilt, toT<T>(glm::normalize(Vec3<double>(0.3, 0.1, 1))),
                              toT<T>(glm::normalize(Vec3<double>(-0.2, 0.4, 1))));
        ASSERT_TRUE(std::isfinite(double(f0.x)) && std::isfinite(double(f0.y)) &&
                    std::isfinite(double(f0.z)))
            << mdf::variantName(v);
        if (mdf::isDensity(v)) {
          const auto s = mdf::sampleMdf(v, lobe, tilt, Vec2<T>(T(0.3), T(0.7)));
          ASSERT_TRUE(s && std::isfinite(double(s->pdf)) &&
                      std::isfinite(double(glm::length(mdftest::toDouble(s->h)))))
              << mdf::variantName(v);
        }
      }
    }
  }
}

// A Tilt made by hand with c = 0 and ñ = (±1, 0, 0) (aggregate initialisation bypasses
// fromNormal): the frame is still orthonormal, not NaN.
TYPED_TEST(Robustness, ShadingFrameOfAnExactlyHorizontalNormalIsOrthonormal) {
  using T = TypeParam;
  for (T sx : {T(1), T(-1)}) {
    const Tilt<T> tilt{Vec2<T>(sx, T(0)), T(0)};
    const mdf::ShadingFrame<T> f = mdf::ShadingFrame<T>::fromTilt(tilt);
    EXPECT_EQ(f.n, Vec3<T>(sx, 0, 0));
    EXPECT_NEAR(double(glm::length(f.t)), 1.0, 1e-6);
    EXPECT_NEAR(double(glm::length(f.b)), 1.0, 1e-6);
    EXPECT_NEAR(double(glm::dot(f.t, f.n)), 0.0, 1e-6);
    EXPECT_NEAR(double(glm::dot(f.b, f.n)), 0.0, 1e-6);
    EXPECT_NEAR(double(glm::dot(f.t, f.b)), 0.0, 1e-6);
  }
}

// expOrZero skips exp where its result rounds to 0 (glibc's errno path): it must return
// exactly what std::exp returns, on both sides of the threshold and across it.
TYPED_TEST(Robustness, ExpGuardChangesNoValue) {
  using T = TypeParam;
  const T lo = sizeof(T) == sizeof(float) ? T(-106) : T(-748);
  size_t nonzero = 0, zero = 0;
  for (T x = lo; x < lo + T(6); x = std::nextafter(x, T(0)) + T(1e-3)) {
    const T want = std::exp(x), got = mdf::expOrZero(x);
    ASSERT_EQ(got, want) << "x=" << x;
    (want > 0 ? nonzero : zero) += 1;
  }
  EXPECT_GT(nonzero, 100u);  // the range straddles the threshold
  EXPECT_GT(zero, 100u);
  EXPECT_EQ(mdf::expOrZero(-std::numeric_limits<T>::infinity()), T(0));
  EXPECT_EQ(mdf::expOrZero(T(0)), T(1));
}

// deformedMdfBatch (batch.h) against deformedMdf over every stiff case. The kernel's
// arithmetic is the scalar code's operation for operation, so the two differ by their
// log and exp only (SLEEF's, within 1 ulp, against libm's): by about 2 ulps of e·L in
// X = log N + e·L, then 2 ulps in the exp. The bound is
//   |batch - scalar| <= 4 eps (2 + |log N| + |log(D/N)|) D + min_T,
// min_T (the smallest normal number) for a result that is subnormal on one side and 0 on
// the other at expOrZero's threshold. Also checked, bit for bit: a batch with one tilt for
// all equals the batch with that tilt repeated, and a point evaluated alone equals its
// value in the batch (so a table baked in batches does not depend on the thread count).
TYPED_TEST(Robustness, BatchAgreesWithTheScalarPath) {
  using T = TypeParam;
  constexpr double eps = std::numeric_limits<T>::epsilon();
  const double minT = std::numeric_limits<T>::min();
  mdftest::Rng rng(32);
  double worstRatio = 0;
  size_t count = 0;
  for (const Tilt<T>& tilt : stiffTilts<T>()) {
    std::vector<Vec3<T>> hs;
    for (Vec3<double> hd : stiffHalfVectors(inDouble(tilt), rng)) hs.push_back(toT<T>(hd));
    for (Vec2<double> q : rimPoints<T>()) hs.push_back(toT<T>(Vec3<double>(q.x, q.y, 0.0)));
    const std::vector<Tilt<T>> repeated(hs.size(), tilt);
    std::vector<T> shared(hs.size()), each(hs.size());
    for (auto [ex, ey] : kStiffLobes) {
      const Lobe<T> lobe{T(ex), T(ey)};
      const double logN = std::abs(double(lobe.logNorm));
      for (Variant v : mdf::kAllVariants) {
        mdf::deformedMdfBatch(v, lobe, {&tilt, 1}, hs, shared);
        mdf::deformedMdfBatch(v, lobe, repeated, hs, each);
        for (size_t k = 0; k < hs.size(); ++k) {
          const double s = mdf::deformedMdf(v, lobe, tilt, hs[k]), b = shared[k];
          ASSERT_EQ(shared[k], each[k]) << mdf::variantName(v) << " point " << k;
          const double logRatio = s > 0 ? std::abs(std::log(s) - double(lobe.logNorm)) : 0;
          const double allowed = 4 * eps * (2 + logN + logRatio) * s + minT;
          ASSERT_LE(std::abs(b - s), allowed)
              << mdf::variantName(v) << " ex=" << ex << " ey=" << ey << " Δ=(" << tilt.delta.x
              << "," << tilt.delta.y << ") h=(" << hs[k].x << "," << hs[k].y << "," << hs[k].z
              << "): batch " << b << ", scalar " << s;
          if (s > minT)
            worstRatio = std::max(worstRatio, std::abs(b - s) / (eps * (2 + logN + logRatio) * s));
          if (k % 7 == 0) {
            T alone = 0;
            mdf::deformedMdfBatch(v, lobe, {&tilt, 1}, {&hs[k], 1}, {&alone, 1});
            ASSERT_EQ(alone, shared[k]) << mdf::variantName(v) << " point " << k << " alone";
          }
          ++count;
        }
      }
    }
  }
  std::cout << "[ batch ] vector kernel: " << (mdf::batchIsVectorized() ? "yes" : "no") << "; "
            << count << " points; worst |batch - scalar| / (eps (2 + |log N| + |log(D/N)|) D) = "
            << worstRatio << " (bound 4)\n";
  EXPECT_GT(count, 100000u);
}

TEST(Batch, RefusesMismatchedSizes) {
  const std::vector<Vec3<float>> h(5, Vec3<float>(0, 0, 1));
  const std::vector<Tilt<float>> tilts(3);
  std::vector<float> out(5), shortOut(4);
  EXPECT_THROW(mdf::deformedMdfBatch(Variant::Mdf, Lobe<float>{10, 10}, tilts, h, out),
               std::invalid_argument);
  EXPECT_THROW(
      mdf::deformedMdfBatch(Variant::Mdf, Lobe<float>{10, 10}, {tilts.data(), 1}, h, shortOut),
      std::invalid_argument);
  EXPECT_NO_THROW(mdf::deformedMdfBatch(Variant::Mdf, Lobe<float>{10, 10}, {tilts.data(), 1},
                                        std::span<const Vec3<float>>(), std::span<float>()));
}

// The condition number κ of the header comment, from the double evaluation.
double conditionNumber(Variant v, Lobe<double> lobe, const Tilt<double>& tilt, Vec3<double> h,
                       double value) {
  if (v == Variant::GltfAniso) {
    // D = 1/(π α_t α_b Q²), Q = (t·h/α_t)² + (b·h/α_b)² + (ñ·h)² (t, b in the geometric
    // plane, MATH.md section 11): an absolute error eps in
    // t·h, b·h or ñ·h moves log D by at most 4 eps (|t·h|/α_t² + |b·h|/α_b² + ñ·h)/Q, which
    // is at most 2 eps (1/α_t + 1/α_b)/(ñ·h) + 4 eps.
    const auto g = mdf::GltfAnisotropy<double>::fromLobe(lobe);
    return 4 + 2 * (1 / g.alphaT() + 1 / g.alphaB()) / std::max(glm::dot(h, tilt.normal()), 1e-300);
  }
  const double logN = mdf::logNormalization(lobe);
  const double x = std::abs(std::log(value) - logN);
  const double eMax = std::max(lobe.ex, lobe.ey);
  double stretch = 0, z = 1, direction = 0;
  const Vec2<double> q(h.x, h.y);
  switch (v) {
    case Variant::Aniso:
      break;
    case Variant::Nmap:
    case Variant::Frame:
    case Variant::GltfAniso:  // returned above
      stretch = 1;
      z = glm::dot(h, tilt.normal());
      break;
    case Variant::Mdf:
    case Variant::MdfJacobian: {
      const mdf::RadialPreimage<double> pre = mdf::inverseRadialWarp(q, tilt);
      stretch = 2 / pre.det;
      z = std::min(h.z, std::sqrt((1 - pre.t) * (1 + pre.t)));
      if (v == Variant::MdfJacobian && pre.t > 0) {
        // det J_T depends on the direction of q - Δ, with |d log det / dψ| <= 2 / sqrt(β̂² + c)
        // (warp_test.cpp): up to 2 / ñ.z next to Δ.
        const Vec2<double> w = glm::normalize(q - tilt.delta);
        direction = 2 / std::sqrt(mdf::sqr(glm::dot(tilt.delta, w)) + tilt.c);
      }
      break;
    }
    case Variant::Mobius: {
      const mdf::MobiusPreimage<double> pre = mdf::inverseMobiusWarpWithJacobian(q, tilt);
      const Vec2<double> d = tilt.delta;
      const double k2 = mdf::sqr(1 - glm::dot(d, q)) + mdf::sqr(d.x * q.y - d.y * q.x);
      stretch = std::max(1.0, tilt.c / k2);
      z = std::min(h.z, pre.pz);
      break;
    }
  }
  // Near a horizon: h·ñ is rotated with an absolute error eps (δ log z = eps/z); the warps
  // rebuild z from a disk point, z² = (1 - r)(1 + r) with an absolute error eps
  // (δ log z = eps/(2z²)).
  double rim = 0;
  if (v == Variant::Nmap || v == Variant::Frame) rim = eMax / std::max(z, 1e-300);
  if (v == Variant::Mdf || v == Variant::MdfJacobian || v == Variant::Mobius)
    rim = eMax / std::max(z * z, 1e-300);
  return 1 + std::abs(logN) + x + stretch * std::sqrt(eMax * (1 + x)) + rim + direction;
}

TEST(FloatAgainstDouble, WithinTheConditionedBound) {
  mdftest::Rng rng(33);
  for (Variant v : mdf::kAllVariants) {
    double worst = 0, worstWellConditioned = 0, worstRatio = 0;
    size_t compared = 0;
    for (const Tilt<float>& tf : stiffTilts<float>()) {
      // The double path gets the very same (float) inputs, so what is measured is the
      // arithmetic of the float path, not the rounding of its inputs.
      const Tilt<double> td = inDouble(tf);
      const Vec2<double> d = td.delta;
      for (auto [ex, ey] : kStiffLobes) {
        const Lobe<double> lobe{ex, ey};
        const Lobe<float> lobeF{float(ex), float(ey)};
        std::vector<Vec3<double>> hs = stiffHalfVectors(td, rng);
        // Points of the lobe, where D is large: drawn from the nearest exact sampler.
        // gltf-aniso's lobe in the extension's frame lies about z, as aniso's does.
        const Variant sampler = v == Variant::Nmap        ? Variant::Frame
                                : v == Variant::GltfAniso ? Variant::Aniso
                                : v == Variant::Mdf       ? Variant::MdfJacobian
                                                          : v;
        for (int k = 0; k < 60; ++k)
          hs.push_back(
              mdf::sampleMdf(sampler, lobe, td, Vec2<double>(rng.uniform(), rng.uniform()))->h);
        const double n = std::exp(mdf::logNormalization(lobe));
        for (Vec3<double> h : hs) {
          const Vec3<float> hf = toT<float>(h);
          const Vec3<double> hd = mdftest::toDouble(hf);
          if (hd.z < 0) continue;
          const double dd = mdf::deformedMdf(v, lobe, td, hd);
          if (!(dd >= 1e-10 * n)) continue;
          // nmap and frame end at ñ's horizon; with e = 0 they jump there from N to 0, so a
          // rounding of h decides (κ = ∞): not compared within 1e-6 of it.
          if ((v == Variant::Nmap || v == Variant::Frame || v == Variant::GltfAniso) &&
              glm::dot(hd, td.normal()) < 1e-6)
            continue;
          const double df = double(mdf::deformedMdf(v, lobeF, tf, hf));
          const double rel = std::abs(df / dd - 1);
          const double kappa = conditionNumber(v, lobe, td, hd, dd);
          const double bound = 8 * kEpsFloat * kappa;
          if (bound >= 0.5) continue;  // no digit to compare: finiteness is checked above
          worst = std::max(worst, rel);
          if (kappa <= 1e3) worstWellConditioned = std::max(worstWellConditioned, rel);
          worstRatio = std::max(worstRatio, rel / (kEpsFloat * kappa));
          ++compared;
          EXPECT_LE(rel, bound) << mdf::variantName(v) << " ex=" << ex << " ey=" << ey << " Δ=("
                                << d.x << "," << d.y << ") h=(" << hd.x << "," << hd.y << ","
                                << hd.z << ") float " << df << " double " << dd << " κ=" << kappa;
        }
      }
    }
    std::cout << "measured float vs double, " << mdf::variantName(v) << " (" << compared
              << " points): worst relative error " << worst
              << ", where κ <= 1e3: " << worstWellConditioned
              << ", worst error / (eps κ) = " << worstRatio << "\n";
    EXPECT_GT(compared, 1000u);
  }
}

// logOneMinus(u, w) (aniso.h) keeps the relative precision of log(1 - u) from the pole to
// the rim for w = 1 - u rounded (what aniso and nmap pass): within 4 ulps of a long double
// reference at 2000 points per decade of u from 1e-30 (1e-300 in double) to 1 - 1e-6.
// log(w) alone, the form it corrects, is off by up to eps/u relative near the pole:
// checked to fail, so the test can tell them apart.
TYPED_TEST(Robustness, LogOneMinusKeepsRelativePrecision) {
  using T = TypeParam;
  const T eps = std::numeric_limits<T>::epsilon();
  const int minDecade = sizeof(T) == sizeof(float) ? -30 : -300;
  double worst = 0, worstPlainLog = 0;
  for (int k = minDecade * 2000; k < 0; ++k) {
    const T u = T(std::pow(10.0L, (long double)k / 2000));
    if (!(u < T(1) - T(1e-6))) continue;
    const long double ref = std::log1p(-(long double)u);
    worst = std::max(worst, double(std::abs(mdf::logOneMinus(u, T(1) - u) / ref - 1)));
    worstPlainLog = std::max(worstPlainLog, double(std::abs(std::log(T(1) - u) / ref - 1)));
  }
  std::cout << "logOneMinus, worst relative error / eps " << worst / eps << "; log(1 - u) alone "
            << worstPlainLog / eps << "\n";
  EXPECT_LE(worst, 4 * eps);
  EXPECT_GT(worstPlainLog, 1e3 * eps);
}

}  // namespace
