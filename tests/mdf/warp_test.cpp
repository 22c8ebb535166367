// The disk warps of warp.h: the radial warp T of Kang 2010 (eq. 3, 4; MATH.md section 4),
// the Jacobian of its push-forward (section 5) and the Möbius warp (section 6), in float
// and in double, over a dense grid, random points and every stiff case of section 8.
//
// Conditioning. T never stretches by more than 2 (J_T = I - Δ p̂ᵀ), so T(T⁻¹(q)) = q holds
// to a few ulps everywhere. T⁻¹ stretches by up to 2 / det J_T(p), det = 1 - p̂·Δ, which
// reaches 1 - |Δ| = 1e-7 where p̂ → Δ̂: the rounding of q alone moves T⁻¹(q) by
// eps / det there. So T⁻¹(T(p)) = p and the error of T⁻¹ against an exact reference are
// checked with that factor: |error| · det <= tol. The Möbius warp M is conformal with
// |M'(z)| = c / |1 + ā z|² and |(M⁻¹)'(w)| = c / |1 - ā w|² (c = 1 - |Δ|²): each
// direction stretches somewhere by up to (1 + |Δ|) / (1 - |Δ|), so both round trips are
// checked with the stretch of their second step as the factor.
//
// Bounds (tol): 1e-12 in double, 1e-5 in float. What the code achieves is printed by each
// test ("measured: ..."); at the time of writing, on x86-64 with GCC 12, over ~5e5 points
// (54 tilts up to |Δ| = 1 - 1e-7, each with a grid, random points, the rim, Δ and its
// neighbours down to the underflow threshold, and the compressed region):
//   T(T⁻¹(q)) - q                     double 7.9e-16   float 4.2e-7   (absolute)
//   (T⁻¹(T(p)) - p) · det             double 8.3e-16   float 4.3e-7   (unscaled: 1.5e-9, 0.76)
//   (T⁻¹(q) - reference) · det        double 8.4e-16   float 4.1e-7
//   det J_T against the reference     within 0.09 of its bound (see that test)
//   (M(M⁻¹(w)) - w) / stretch         double 5.7e-16   float 5.0e-7   (unscaled: 6.0e-9, 1.9)
//   (M⁻¹(M(z)) - z) / stretch         double 5.7e-16   float 5.0e-7   (unscaled: 6.2e-9, 1.9)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "mdf/warp.h"
#include "test_support.h"

namespace {

using mdf::Tilt;
using mdf::Vec2;
using mdftest::Rng;

using mdftest::kPi;

template <class T>
struct Precision;
template <>
struct Precision<double> {
  static constexpr double kTol = 1e-12;
  static constexpr const char* kName = "double";
};
template <>
struct Precision<float> {
  static constexpr double kTol = 1e-5;
  static constexpr const char* kName = "float";
};

template <class T>
constexpr double kEps = std::numeric_limits<T>::epsilon();

// The tilt of magnitude r at angle `angle`, rounded to T and pulled back inside the
// disk by an ulp where rounding put it on or over the circle (|Δ| = 1 - 1e-7 in float).
template <class T>
Tilt<T> makeTilt(double r, double angle) {
  Vec2<T> d = mdftest::toPrecision<T>(Vec2<double>(r * std::cos(angle), r * std::sin(angle)));
  while (std::hypot(d.x, d.y) >= T(1)) d *= T(1) - std::numeric_limits<T>::epsilon();
  return Tilt<T>::fromDelta(d);
}

// MATH.md section 8: |Δ| from 0 to 1 - 1e-7, on and off the axes.
std::vector<std::pair<double, double>> stiffTiltParams() {
  std::vector<std::pair<double, double>> out;
  for (double r : {0.0, 1e-7, 0.3, 0.5, 0.8, 0.95, 0.99, 1 - 1e-4, 1 - 1e-7})
    for (double a : {0.0, 0.6, kPi / 2, kPi, 4.0, -kPi / 4}) {
      out.emplace_back(r, a);
      if (r == 0) break;
    }
  return out;
}

using mdftest::toDouble;

// Disk points for one tilt: a dense grid, uniform random points, the rim (on it and
// just inside), q = Δ and points just beside it, and the compressed region next to the
// rim in the direction of Δ. Given in double; callers round them to T.
std::vector<Vec2<double>> probePoints(Vec2<double> delta, Rng& rng) {
  std::vector<Vec2<double>> pts;
  const int n = 40;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const Vec2<double> p(double(i) / n, double(j) / n);
      if (glm::dot(p, p) <= 1) pts.push_back(p);
    }
  for (int k = 0; k < 4000; ++k) pts.push_back(rng.disk());
  for (int k = 0; k < 500; ++k) {
    const double b = rng.uniform(0, 2 * kPi);
    const Vec2<double> rim(std::cos(b), std::sin(b));
    pts.push_back(rim);
    pts.push_back((1 - 1e-9) * rim);
  }
  for (double e : {0.0, 1e-300, 1e-30, 1e-15, 1e-10, 1e-6, 1e-3})
    for (double b : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0})
      pts.push_back(delta + e * Vec2<double>(std::cos(b), std::sin(b)));
  const double r = glm::length(delta);
  if (r > 0) {
    const Vec2<double> u = delta / r;
    for (double e : {0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3})
      for (double b : {-1e-3, 0.0, 1e-6, 1e-3, 0.1, kPi}) {
        const Vec2<double> v(u.x * std::cos(b) - u.y * std::sin(b),
                             u.x * std::sin(b) + u.y * std::cos(b));
        pts.push_back((1 - e) * v);
      }
  }
  return pts;
}

// The points of probePoints rounded to T, those that rounding put outside the disk
// dropped.
// Also the neighbours of Δ one ulp away in T, and Δ + ε·(cos b, sin b) computed in T for ε
// down to the underflow threshold (where q - Δ is representable: on an axis of Δ = 0, or
// across a component of Δ that is itself tiny).
template <class T>
std::vector<Vec2<T>> roundedProbePoints(const Tilt<T>& tilt, Rng& rng) {
  std::vector<Vec2<T>> out;
  for (Vec2<double> p : probePoints(toDouble(tilt.delta), rng)) {
    const Vec2<T> q = mdftest::toPrecision<T>(p);
    if (std::hypot(q.x, q.y) <= T(1)) out.push_back(q);
  }
  const T inf = std::numeric_limits<T>::infinity();
  auto step = [&](T x, int s) { return s == 0 ? x : std::nextafter(x, T(s) * inf); };
  for (int sx : {-1, 0, 1})
    for (int sy : {-1, 0, 1}) out.emplace_back(step(tilt.delta.x, sx), step(tilt.delta.y, sy));
  for (double e : {1e-12, 1e-20, 1e-30, 1e-37, 1e-100, 1e-200, 1e-300})
    for (double b : {0.0, 0.7, kPi / 2, 3.0}) {
      const Vec2<T> q =
          tilt.delta + mdftest::toPrecision<T>(Vec2<double>(e * std::cos(b), e * std::sin(b)));
      if (std::hypot(q.x, q.y) <= T(1)) out.push_back(q);
    }
  return out;
}

// T⁻¹ in long double by the normalised form of MATH.md section 4 (steps 1-3), written
// independently of warp.h: the reference for the forward error.
struct Reference {
  long double px = 0, py = 0;  // T⁻¹(q)
  long double det = 1;         // 1 - R'·Δ
  long double root = 1;        // sqrt(β² + c), β = Δ·d: 1 / root bounds d log det / dψ
};

Reference referenceInverse(Vec2<double> q, Vec2<double> delta) {
  using LD = long double;
  const LD dx = delta.x, dy = delta.y;
  const LD r = std::hypot(dx, dy);
  const LD c = (1 - r) * (1 + r);
  const LD vx = LD(q.x) - dx, vy = LD(q.y) - dy;
  const LD len = std::hypot(vx, vy);
  if (len == 0) return {};
  const LD ux = vx / len, uy = vy / len;
  const LD beta = dx * ux + dy * uy;
  const LD root = std::sqrt(beta * beta + c);
  const LD s = beta > 0 ? c / (beta + root) : root - beta;
  const LD rx = dx + s * ux, ry = dy + s * uy;  // R' on the circle
  const LD t = std::min<LD>(len / s, 1);
  return {t * rx, t * ry, 1 - (rx * dx + ry * dy), root};
}

// det J_T(p) = 1 - p̂·Δ, in long double; at p = 0, where it depends on the direction, its
// smallest value 1 - |Δ| (the worst conditioning nearby).
double detAt(Vec2<double> p, Vec2<double> delta) {
  using LD = long double;
  const LD r = std::hypot(LD(p.x), LD(p.y));
  if (r == 0) return double(1 - std::hypot(LD(delta.x), LD(delta.y)));
  return double(1 - (LD(p.x) * delta.x + LD(p.y) * delta.y) / r);
}

double distance(Vec2<double> a, Vec2<double> b) {
  return glm::length(a - b);
}

template <class T>
class RadialWarpTest : public ::testing::Test {};
template <class T>
class MobiusWarpTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RadialWarpTest, Precisions);
TYPED_TEST_SUITE(MobiusWarpTest, Precisions);

TYPED_TEST(RadialWarpTest, ForwardAfterInverseIsIdentityEverywhere) {
  using T = TypeParam;
  const double tol = Precision<T>::kTol;
  Rng rng(11);
  double worst = 0, worstOutside = 0;
  size_t count = 0;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    for (Vec2<T> q : roundedProbePoints(tilt, rng)) {
      const mdf::RadialPreimage<T> pre = mdf::inverseRadialWarp(q, tilt);
      const Vec2<double> p = toDouble(pre.p);
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(double(pre.det)))
          << "q=(" << q.x << "," << q.y << ") |Δ|=" << r;
      const double err = distance(toDouble(mdf::radialWarp(pre.p, tilt)), toDouble(q));
      worst = std::max(worst, err);
      worstOutside = std::max(worstOutside, glm::length(p) - 1);
      EXPECT_LE(err, tol) << "q=(" << q.x << "," << q.y << ") Δ=(" << tilt.delta.x << ","
                          << tilt.delta.y << ")";
      // t is |T⁻¹(q)| by construction, and lies in [0, 1].
      EXPECT_GE(pre.t, T(0));
      EXPECT_LE(pre.t, T(1));
      EXPECT_NEAR(double(pre.t), glm::length(p), 4 * kEps<T>);
      ++count;
    }
  }
  EXPECT_LE(worstOutside, 4 * kEps<T>);  // T⁻¹ maps the disk into the disk
  std::cout << "measured (" << Precision<T>::kName << ", " << count
            << " points): max |T(T^-1(q)) - q| = " << worst
            << ", max |T^-1(q)| - 1 = " << worstOutside << "\n";
  ::testing::Test::RecordProperty("max_forward_after_inverse", std::to_string(worst));
}

TYPED_TEST(RadialWarpTest, InverseAfterForwardWithinConditionedBound) {
  using T = TypeParam;
  const double tol = Precision<T>::kTol;
  Rng rng(12);
  double worst = 0, worstScaled = 0;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    const Vec2<double> delta = toDouble(tilt.delta);
    for (Vec2<T> p : roundedProbePoints(tilt, rng)) {
      const Vec2<T> back = mdf::inverseRadialWarp(mdf::radialWarp(p, tilt), tilt).p;
      const double err = distance(toDouble(back), toDouble(p));
      const double det = detAt(toDouble(p), delta);
      worst = std::max(worst, err);
      worstScaled = std::max(worstScaled, err * det);
      EXPECT_LE(err * det, tol) << "p=(" << p.x << "," << p.y << ") Δ=(" << tilt.delta.x << ","
                                << tilt.delta.y << ") det=" << det;
    }
  }
  std::cout << "measured (" << Precision<T>::kName << "): max |T^-1(T(p)) - p| = " << worst
            << ", max of it times det = " << worstScaled << "\n";
}

TYPED_TEST(RadialWarpTest, InverseAndDeterminantMatchLongDoubleReference) {
  using T = TypeParam;
  const double tol = Precision<T>::kTol;
  Rng rng(13);
  double worstScaled = 0, worstDet = 0;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    const Vec2<double> delta = toDouble(tilt.delta);
    for (Vec2<T> q : roundedProbePoints(tilt, rng)) {
      const mdf::RadialPreimage<T> pre = mdf::inverseRadialWarp(q, tilt);
      const Reference ref = referenceInverse(toDouble(q), delta);
      const double det = double(ref.det);
      const double err = distance(toDouble(pre.p), Vec2<double>(double(ref.px), double(ref.py)));
      worstScaled = std::max(worstScaled, err * det);
      EXPECT_LE(err * det, tol) << "q=(" << q.x << "," << q.y << ")";
      // det J_T from the stable form (ℓ/t² + c)/2 against 1 - R'·Δ in long double (good to
      // ~1e-19 / det). det depends on q through the direction d of q - Δ only, with
      // |d log det / dψ| <= 2 / sqrt(β² + c); β = Δ·(q - Δ) has a rounding error of eps in
      // that direction, so the bound carries that factor (1 / sqrt(c) = 2200 at
      // |Δ| = 1 - 1e-7, next to Δ in the direction across Δ). What it excludes is the
      // 1 / det growth of the textbook 1 - R'·Δ.
      if (pre.t > T(0)) {
        const double rel = std::abs(double(pre.det) / det - 1);
        const double bound = 16 * kEps<T> * (1 + 2 / double(ref.root)) + 1e-17 / det;
        worstDet = std::max(worstDet, rel / bound);
        EXPECT_LE(rel, bound) << "q=(" << q.x << "," << q.y << ")";
      }
    }
  }
  std::cout << "measured (" << Precision<T>::kName
            << "): max |T^-1(q) - ref| * det = " << worstScaled
            << ", max relative error of det J_T / its bound = " << worstDet << "\n";
}

TYPED_TEST(RadialWarpTest, CentreGoesToDeltaAndCircleStaysPut) {
  using T = TypeParam;
  Rng rng(14);
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    // 0 ↦ Δ and Δ ↦ 0 exactly, with the documented det = 1 at the centre.
    const Vec2<T> image = mdf::radialWarp(Vec2<T>(0, 0), tilt);
    EXPECT_EQ(image.x, tilt.delta.x);
    EXPECT_EQ(image.y, tilt.delta.y);
    const mdf::RadialPreimage<T> atDelta = mdf::inverseRadialWarp(tilt.delta, tilt);
    EXPECT_EQ(atDelta.p.x, T(0));
    EXPECT_EQ(atDelta.p.y, T(0));
    EXPECT_EQ(atDelta.t, T(0));
    EXPECT_EQ(atDelta.det, T(1));
    // The points of the circle that are exact in floating point: T fixes them exactly;
    // T⁻¹ to a few roundings of t = (β + ρ)/c, over det where T⁻¹ stretches.
    for (Vec2<T> rim : {Vec2<T>(1, 0), Vec2<T>(0, 1), Vec2<T>(-1, 0), Vec2<T>(0, -1)}) {
      const Vec2<T> fixed = mdf::radialWarp(rim, tilt);
      EXPECT_EQ(fixed.x, rim.x);
      EXPECT_EQ(fixed.y, rim.y);
      const mdf::RadialPreimage<T> pre = mdf::inverseRadialWarp(rim, tilt);
      const double det = detAt(toDouble(rim), toDouble(tilt.delta));
      EXPECT_LE((1 - double(pre.t)) * det, 8 * kEps<T>);
      EXPECT_LE(distance(toDouble(pre.p), toDouble(rim)) * det, 8 * kEps<T>);
    }
    // Other points of the circle are a rounding error off it: T moves them by a few ulps,
    // T⁻¹ by that error over det (see the top of this file).
    for (int k = 0; k < 720; ++k) {
      const double b = (k + rng.uniform()) * kPi / 360;
      const Vec2<T> rim = mdftest::toPrecision<T>(Vec2<double>(std::cos(b), std::sin(b)));
      EXPECT_LE(distance(toDouble(mdf::radialWarp(rim, tilt)), toDouble(rim)), 4 * kEps<T>);
      const mdf::RadialPreimage<T> pre = mdf::inverseRadialWarp(rim, tilt);
      const double det = detAt(toDouble(rim), toDouble(tilt.delta));
      EXPECT_LE(distance(toDouble(pre.p), toDouble(rim)) * det, 4 * kEps<T>);
      EXPECT_GE(double(pre.t), 1 - 4 * kEps<T> / det);
    }
  }
}

// det J_T and the density factor against central differences of T, in double.
TEST(RadialWarpJacobian, MatchesFiniteDifferences) {
  Rng rng(15);
  double worstDet = 0, worstFactor = 0;
  for (double r : {0.0, 0.3, 0.8, 0.95, 0.99}) {
    const Tilt<double> tilt = makeTilt<double>(r, 0.7);
    for (int k = 0; k < 20000; ++k) {
      const Vec2<double> p = rng.disk(0.995);
      if (glm::length(p) < 1e-3) continue;  // T is not differentiable at 0
      const double h = 1e-6;
      auto T = [&](Vec2<double> x) { return mdf::radialWarp(x, tilt); };
      const Vec2<double> dx = (T(p + Vec2<double>(h, 0)) - T(p - Vec2<double>(h, 0))) / (2 * h);
      const Vec2<double> dy = (T(p + Vec2<double>(0, h)) - T(p - Vec2<double>(0, h))) / (2 * h);
      const double detFd = dx.x * dy.y - dx.y * dy.x;
      const Vec2<double> q = T(p);
      const mdf::RadialPreimage<double> pre = mdf::inverseRadialWarp(q, tilt);
      const double relDet = std::abs(pre.det / detFd - 1);
      // D_J = D(p) · (q.z / p.z) / det: the factor that keeps ∫ D dω (dω = dq / z).
      const double factorFd = mdftest::overDisk(q).z / (mdftest::overDisk(p).z * detFd);
      const double relFactor = std::abs(mdf::radialJacobianFactor(pre) / factorFd - 1);
      worstDet = std::max(worstDet, relDet);
      worstFactor = std::max(worstFactor, relFactor);
      // Central differences with h = 1e-6: truncation ~h²·|T'''| and rounding ~1e-16/h.
      ASSERT_LE(relDet, 1e-6) << "p=(" << p.x << "," << p.y << ") |Δ|=" << r;
      ASSERT_LE(relFactor, 1e-6) << "p=(" << p.x << "," << p.y << ") |Δ|=" << r;
    }
  }
  std::cout << "measured: det J_T vs finite differences " << worstDet << ", factor " << worstFactor
            << "\n";
}

// At q = Δ (p = 0), q.z / p.z = ñ.z and det = 1 by convention: J = sqrt(c). Just beside
// Δ, J = sqrt(c)/det(direction), for q - Δ down to the underflow threshold of T (where ℓ,
// t² and β² flush to 0 and det came out as inf, D_J as NaN, before warp.h switched to the
// normalised form there).
TYPED_TEST(RadialWarpTest, JacobianAtAndBesideDelta) {
  using T = TypeParam;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    const mdf::RadialPreimage<T> atDelta = mdf::inverseRadialWarp(tilt.delta, tilt);
    EXPECT_NEAR(double(mdf::radialJacobianFactor(atDelta)), std::sqrt(double(tilt.c)),
                4 * kEps<T> * std::sqrt(double(tilt.c)));
    for (double e : {1e-6, 1e-12, 1e-20, 1e-30, 1e-37, 1e-100, 1e-200, 1e-300})
      for (double b : {0.0, 1.0, 2.0, 4.0}) {
        const Vec2<T> offset =
            mdftest::toPrecision<T>(Vec2<double>(e * std::cos(b), e * std::sin(b)));
        const Vec2<T> q = tilt.delta + offset;  // equal to Δ where Δ's ulp swallows it
        if (q == tilt.delta || std::hypot(q.x, q.y) > T(1)) continue;
        const mdf::RadialPreimage<T> pre = mdf::inverseRadialWarp(q, tilt);
        const Reference ref = referenceInverse(toDouble(q), toDouble(tilt.delta));
        const double j = double(mdf::radialJacobianFactor(pre));
        ASSERT_TRUE(std::isfinite(double(pre.det)) && std::isfinite(j)) << "ε=" << e;
        // As in InverseAndDeterminantMatchLongDoubleReference (the reference's own error is
        // ~1e-19 / det).
        const double bound = 16 * kEps<T> * (1 + 2 / double(ref.root)) + 1e-17 / double(ref.det);
        EXPECT_NEAR(double(pre.det), double(ref.det), bound * double(ref.det)) << "ε=" << e;
        EXPECT_LE(distance(toDouble(mdf::radialWarp(pre.p, tilt)), toDouble(q)),
                  Precision<T>::kTol);
      }
  }
}

// The factor mdf-jacobian evaluates, radialJacobianFactor(RadialPreimageCore, tilt) (one
// square root, one division, from t and ℓ), against the form through det J_T over every
// probe point of every stiff tilt: the same number to rounding. Both are sums of terms
// >= 0 whose rounding errors are a few ulps each; they differ only in the clamp of t at
// the rim (the first uses the unclamped t throughout), which is itself a rounding.
TYPED_TEST(RadialWarpTest, OneDivisionJacobianFactorMatchesTheDeterminantForm) {
  using T = TypeParam;
  Rng rng(7);
  double worst = 0;
  size_t count = 0;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    for (Vec2<T> q : roundedProbePoints(tilt, rng)) {
      const double viaDet = double(mdf::radialJacobianFactor(mdf::inverseRadialWarp(q, tilt)));
      const double fast = double(mdf::radialJacobianFactor(mdf::radialPreimage(q, tilt), tilt));
      ASSERT_TRUE(std::isfinite(fast) && fast > 0) << "q=(" << q.x << "," << q.y << ")";
      const double rel = std::abs(fast / viaDet - 1);
      worst = std::max(worst, rel);
      ++count;
      EXPECT_LE(rel, 16 * kEps<T>) << "|Δ|=" << r << " q=(" << q.x << "," << q.y << ")";
    }
  }
  std::cout << "measured (" << Precision<T>::kName << ", " << count
            << " points): one-division factor vs det form, worst relative difference " << worst
            << "\n";
}

// At the rim q.z/p.z → sqrt(det): the factor tends to 1/sqrt(det) and is continuous there.
TEST(RadialWarpJacobian, FactorIsContinuousAtTheRim) {
  for (double r : {0.3, 0.9, 1 - 1e-7}) {
    const Tilt<double> tilt = makeTilt<double>(r, 2.0);
    for (double b : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0}) {
      const Vec2<double> rim(std::cos(b), std::sin(b));
      const mdf::RadialPreimage<double> onRim = mdf::inverseRadialWarp(rim, tilt);
      const double atRim = mdf::radialJacobianFactor(onRim);
      // An ulp inside: T⁻¹ stretches the distance to the rim by up to 1/det, and J varies
      // by (1 - t)·c / (4 det) relative: 1e-9 at |Δ| = 1 - 1e-7.
      const Vec2<double> inside = (1 - 2e-16) * rim;
      const double near = mdf::radialJacobianFactor(mdf::inverseRadialWarp(inside, tilt));
      EXPECT_TRUE(std::isfinite(atRim));
      EXPECT_NEAR(atRim, 1 / std::sqrt(onRim.det), 1e-12 * atRim);
      EXPECT_NEAR(near, atRim, 1e-8 * atRim) << "|Δ|=" << r << " b=" << b;
    }
  }
}

TYPED_TEST(MobiusWarpTest, RoundTripsWithinConditionedBound) {
  using T = TypeParam;
  const double tol = Precision<T>::kTol;
  Rng rng(16);
  double worstFwd = 0, worstFwdScaled = 0, worstInv = 0, worstInvScaled = 0;
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    const Vec2<double> d = toDouble(tilt.delta);
    const double c = double(tilt.c);
    for (Vec2<T> w : roundedProbePoints(tilt, rng)) {
      const Vec2<double> wd = toDouble(w);
      // M(M⁻¹(w)): M's stretch at M⁻¹(w) is |1 - ā w|² / c.
      const Vec2<T> p = mdf::inverseMobiusWarp(w, tilt);
      ASSERT_LE(std::hypot(double(p.x), double(p.y)), 1 + 2 * kEps<T>);
      const double fwd = distance(toDouble(mdf::mobiusWarp(p, tilt)), wd);
      const double k2 = mdf::sqr(1 - glm::dot(d, wd)) + mdf::sqr(d.x * wd.y - d.y * wd.x);
      const double stretchFwd = std::max(1.0, k2 / c);
      // M⁻¹(M(z)), z = w: M⁻¹'s stretch at M(z) is |1 + ā z|² / c.
      const Vec2<T> img = mdf::mobiusWarp(w, tilt);
      ASSERT_LE(std::hypot(double(img.x), double(img.y)), 1 + 2 * kEps<T>);
      const double inv = distance(toDouble(mdf::inverseMobiusWarp(img, tilt)), wd);
      const double g2 = mdf::sqr(1 + glm::dot(d, wd)) + mdf::sqr(d.x * wd.y - d.y * wd.x);
      const double stretchInv = std::max(1.0, g2 / c);
      worstFwd = std::max(worstFwd, fwd);
      worstInv = std::max(worstInv, inv);
      worstFwdScaled = std::max(worstFwdScaled, fwd / stretchFwd);
      worstInvScaled = std::max(worstInvScaled, inv / stretchInv);
      EXPECT_LE(fwd, tol * stretchFwd) << "w=(" << w.x << "," << w.y << ") |Δ|=" << r;
      EXPECT_LE(inv, tol * stretchInv) << "z=(" << w.x << "," << w.y << ") |Δ|=" << r;
    }
  }
  std::cout << "measured (" << Precision<T>::kName << "): max |M(M^-1(w)) - w| = " << worstFwd
            << " (scaled " << worstFwdScaled << "), max |M^-1(M(z)) - z| = " << worstInv
            << " (scaled " << worstInvScaled << ")\n";
}

TYPED_TEST(MobiusWarpTest, CentreGoesToDeltaAndCircleStaysOnCircle) {
  using T = TypeParam;
  const double eps = kEps<T>;
  Rng rng(17);
  for (auto [r, a] : stiffTiltParams()) {
    const Tilt<T> tilt = makeTilt<T>(r, a);
    const Vec2<T> image = mdf::mobiusWarp(Vec2<T>(0, 0), tilt);
    EXPECT_LE(distance(toDouble(image), toDouble(tilt.delta)), 2 * eps);
    const Vec2<T> back = mdf::inverseMobiusWarp(tilt.delta, tilt);
    EXPECT_EQ(back.x, T(0));
    EXPECT_EQ(back.y, T(0));
    // Rim points are a rounding error off the circle, and each map stretches that error
    // by its |derivative|: c/|1 + ā z|² for M, c/|1 - ā w|² for M⁻¹.
    const Vec2<double> d = toDouble(tilt.delta);
    const double c = double(tilt.c);
    for (int k = 0; k < 720; ++k) {
      const double b = (k + rng.uniform()) * kPi / 360;
      const Vec2<T> rim = mdftest::toPrecision<T>(Vec2<double>(std::cos(b), std::sin(b)));
      const Vec2<double> w = toDouble(rim);
      const double cross2 = mdf::sqr(d.x * w.y - d.y * w.x);
      const double stretchM = c / (mdf::sqr(1 + glm::dot(d, w)) + cross2);
      const double stretchMinv = c / (mdf::sqr(1 - glm::dot(d, w)) + cross2);
      EXPECT_NEAR(glm::length(toDouble(mdf::mobiusWarp(rim, tilt))), 1.0,
                  8 * eps * std::max(1.0, stretchM));
      EXPECT_NEAR(glm::length(toDouble(mdf::inverseMobiusWarp(rim, tilt))), 1.0,
                  8 * eps * std::max(1.0, stretchMinv));
    }
  }
}

// The density factor c^(3/2)/k³ and p.z of inverseMobiusWarpWithJacobian against central
// differences of M⁻¹ and a direct sqrt(1 - |p|²), in double.
TEST(MobiusWarpJacobian, MatchesFiniteDifferences) {
  Rng rng(18);
  double worst = 0;
  for (double r : {0.0, 0.3, 0.8, 0.95, 0.99}) {
    const Tilt<double> tilt = makeTilt<double>(r, -1.1);
    for (int k = 0; k < 20000; ++k) {
      const Vec2<double> q = rng.disk(0.995);
      const double h = 1e-6;
      auto Minv = [&](Vec2<double> x) { return mdf::inverseMobiusWarp(x, tilt); };
      const Vec2<double> dx =
          (Minv(q + Vec2<double>(h, 0)) - Minv(q - Vec2<double>(h, 0))) / (2 * h);
      const Vec2<double> dy =
          (Minv(q + Vec2<double>(0, h)) - Minv(q - Vec2<double>(0, h))) / (2 * h);
      const double detFd = dx.x * dy.y - dx.y * dy.x;
      const mdf::MobiusPreimage<double> pre = mdf::inverseMobiusWarpWithJacobian(q, tilt);
      const Vec2<double> p = Minv(q);
      EXPECT_LE(distance(pre.p, p), 1e-14);
      const double pz = mdftest::overDisk(p).z;
      // p.z from the identity 1 - |M⁻¹(q)|² = c (1 - |q|²)/k²: no cancellation, so at
      // least as good as sqrt(1 - |p|²), which loses digits as |p| → 1.
      EXPECT_NEAR(pre.pz, pz, 1e-12 / pz);
      const double factorFd = mdftest::overDisk(q).z / pz * detFd;
      const double rel = std::abs(pre.factor / factorFd - 1);
      worst = std::max(worst, rel);
      ASSERT_LE(rel, 1e-6) << "q=(" << q.x << "," << q.y << ") |Δ|=" << r;
    }
  }
  std::cout << "measured: Möbius density factor vs finite differences " << worst << "\n";
}

}  // namespace
