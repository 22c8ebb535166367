// Test support for libmdf: adaptive quadrature on the sphere, an orthonormal basis built
// independently of libmdf's ShadingFrame, and pbrt-v4's chi-square machinery.
//
// The quadrature never uses the warps of warp.h as its change of variables (that would
// make the integral tests circular): integrals are taken in spherical coordinates (θ, φ)
// about the axis of a lobe, dω = sinθ dθ dφ, with geometric breakpoints in θ so that the
// lobe is resolved however narrow it is, and global adaptive Gauss–Kronrod (G7/K15,
// QUADPACK's QAG) on both coordinates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>
#include <queue>
#include <random>
#include <vector>

#include "mdf/variants.h"
#include "mdf/vec.h"

namespace mdf {
// How GoogleTest, and so CTest, names a test parameter of type Variant (found by ADL).
inline void PrintTo(Variant v, std::ostream* os) {
  *os << variantName(v);
}
}  // namespace mdf

namespace mdftest {

using mdf::Vec2;
using mdf::Vec3;

inline constexpr double kPi = mdf::kPi<double>;
inline constexpr double kTwoPi = 2 * mdf::kPi<double>;

// The tilt of slope length r at azimuth `degrees`.
inline mdf::Tilt<double> tiltAt(double r, double degrees) {
  const double a = degrees * kPi / 180;
  return mdf::Tilt<double>::fromDelta(mdf::Vec2<double>(r * std::cos(a), r * std::sin(a)));
}

// ---------------------------------------------------------------------------------------
// One-dimensional global adaptive Gauss–Kronrod quadrature.

struct QuadResult {
  double value = 0;
  double error = 0;  // |K15 - G7| summed over the final intervals
  int evaluations = 0;
};

namespace quad {

// QUADPACK's 15-point Kronrod rule (nodes xgk[0..7], xgk[7] = 0) and the 7-point Gauss
// rule on the odd Kronrod nodes.
inline constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
inline constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct Interval {
  double a, b, value, error;
  bool operator<(const Interval& o) const { return error < o.error; }
};

template <class F>
Interval gk15(const F& f, double a, double b) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double kronrod = fc * kWgk[7], gauss = fc * kWg[3];
  for (int k = 0; k < 7; ++k) {
    const double fs = f(c - h * kXgk[k]) + f(c + h * kXgk[k]);
    kronrod += kWgk[k] * fs;
    if (k % 2 == 1) gauss += kWg[k / 2] * fs;
  }
  return {a, b, kronrod * h, std::abs(kronrod - gauss) * h};
}

}  // namespace quad

// ∫ f over [breaks.front(), breaks.back()], starting from the panels between consecutive
// breakpoints, bisecting the panel with the largest error estimate until the summed
// estimate is below max(absTol, relTol·|value|) or maxIntervals is reached.
template <class F>
QuadResult integrateAdaptive(const F& f, const std::vector<double>& breaks, double absTol,
                             double relTol, int maxIntervals = 2000) {
  std::priority_queue<quad::Interval> heap;
  QuadResult r;
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    if (!(breaks[k + 1] > breaks[k])) continue;
    const quad::Interval iv = quad::gk15(f, breaks[k], breaks[k + 1]);
    r.evaluations += 15;
    r.value += iv.value;
    r.error += iv.error;
    heap.push(iv);
  }
  while (!heap.empty() && r.error > std::max(absTol, relTol * std::abs(r.value)) &&
         int(heap.size()) < maxIntervals) {
    const quad::Interval worst = heap.top();
    heap.pop();
    const double mid = 0.5 * (worst.a + worst.b);
    const quad::Interval left = quad::gk15(f, worst.a, mid);
    const quad::Interval right = quad::gk15(f, mid, worst.b);
    r.evaluations += 30;
    r.value += left.value + right.value - worst.value;
    r.error += left.error + right.error - worst.error;
    heap.push(left);
    heap.push(right);
  }
  // Re-sum: the running sums above drift by rounding after many updates.
  r.value = 0;
  r.error = 0;
  while (!heap.empty()) {
    r.value += heap.top().value;
    r.error += heap.top().error;
    heap.pop();
  }
  return r;
}

// Breakpoints 0, hi·ratio^(n-1), ..., hi·ratio, hi: panels that shrink geometrically
// towards 0, where every lobe of these tests peaks.
inline std::vector<double> geometricBreaks(double hi, double ratio, int n) {
  std::vector<double> b{0.0};
  for (int k = n - 1; k >= 1; --k) b.push_back(hi * std::pow(ratio, k));
  b.push_back(hi);
  return b;
}

inline std::vector<double> uniformBreaks(double lo, double hi, int n) {
  std::vector<double> b;
  for (int k = 0; k <= n; ++k) b.push_back(lo + (hi - lo) * k / n);
  return b;
}

// ---------------------------------------------------------------------------------------
// Directions.

// An orthonormal basis (e1, e2, m) about the unit vector m (Duff et al., "Building an
// orthonormal basis, revisited", JCGT 2017): independent of libmdf's ShadingFrame.
struct Basis {
  Vec3<double> e1, e2, m;

  explicit Basis(Vec3<double> axis) : m(axis) {
    const double sign = std::copysign(1.0, m.z);
    const double a = -1.0 / (sign + m.z);
    const double b = m.x * m.y * a;
    e1 = Vec3<double>(1.0 + sign * m.x * m.x * a, sign * b, -sign * m.x);
    e2 = Vec3<double>(b, sign + m.y * m.y * a, -m.y);
  }
  Vec3<double> dir(double theta, double phi) const {
    const double st = std::sin(theta);
    return std::cos(theta) * m + st * (std::cos(phi) * e1 + std::sin(phi) * e2);
  }
  // Polar angles of a unit vector in this basis; φ in [0, 2π).
  double theta(Vec3<double> v) const {
    return std::atan2(glm::length(glm::cross(v, m)), glm::dot(v, m));
  }
  double phi(Vec3<double> v) const {
    const double p = std::atan2(glm::dot(v, e2), glm::dot(v, e1));
    return p < 0 ? p + kTwoPi : p;
  }
  // The largest θ at azimuth φ for which dir(θ, φ) stays on the positive side of the
  // plane with unit normal n (n·m > 0): n·dir = cosθ (n·m) + sinθ a(φ) = 0.
  double thetaMax(Vec3<double> n, double phi) const {
    const double a = std::cos(phi) * glm::dot(n, e1) + std::sin(phi) * glm::dot(n, e2);
    return std::atan2(glm::dot(n, m), -a);
  }
};

// Rounding test inputs to float (or keeping them in double), through calls the optimiser
// may not inline. GCC 12.2 at -O2 and -O3 (the SLP vectorizer) drops the rounding of
// double → float → double on glm vectors built in a loop: Vec3<float>(float(x), ...)
// followed by Vec3<double>(hf.x, ...) kept every double digit, so the "float" inputs of
// a float-against-double comparison were not floats (clang 14 and GCC at -O1 are right;
// -fno-tree-vectorize or -frounding-math avoid it). A call boundary forces the rounding.
template <class T>
[[gnu::noinline]] Vec2<T> toPrecision(Vec2<double> v) {
  return Vec2<T>(T(v.x), T(v.y));
}
template <class T>
[[gnu::noinline]] Vec3<T> toPrecision(Vec3<double> v) {
  return Vec3<T>(T(v.x), T(v.y), T(v.z));
}
template <class T>
[[gnu::noinline]] Vec2<double> toDouble(Vec2<T> v) {
  return Vec2<double>(double(v.x), double(v.y));
}
template <class T>
[[gnu::noinline]] Vec3<double> toDouble(Vec3<T> v) {
  return Vec3<double>(double(v.x), double(v.y), double(v.z));
}

// Unit vector over the disk point p, z from (1 - r)(1 + r) (independent of disk.h).
inline Vec3<double> overDisk(Vec2<double> p) {
  const double r = std::hypot(p.x, p.y);
  return Vec3<double>(p.x, p.y, std::sqrt(std::max(0.0, (1 - r) * (1 + r))));
}

struct DiskQuadOptions {
  double absTol = 1e-9;  // of the outer (ψ) integral
  double relTol = 1e-9;
  double innerRel = 1e-10;  // of each radial integral, relative to its value
  int radialPanels = 24;    // geometric panels in τ, ratio 1/2: the first ends at 2^-23
  int anglePanels = 64;
  int maxIntervals = 4000;
  // A point where the integrand is not smooth (nmap at the base pole, where φ_h is
  // undefined), in polar coordinates about the centre: breakpoints cluster towards it
  // on both coordinates. Ignored when kinkRho <= 0.
  double kinkRho = 0, kinkPsi = 0;
};

// Breakpoints that cluster geometrically on both sides of x0 (within [lo, hi]), added
// to `b`, which is then sorted.
inline void addCluster(std::vector<double>& b, double x0, double width, double lo, double hi,
                       int n = 12) {
  for (int k = 0; k < n; ++k) {
    const double w = width * std::pow(0.5, k);
    for (double x : {x0 - w, x0 + w})
      if (x > lo && x < hi) b.push_back(x);
  }
  if (x0 > lo && x0 < hi) b.push_back(x0);
  std::sort(b.begin(), b.end());
}

struct QuadEstimate {
  double value = 0;
  double error = 0;
  int64_t evaluations = 0;
};

// ∫ f(h) dω over the hemisphere of directions h = toDirection(q, z(q)), q in the unit disk,
// in polar coordinates about the disk point `centre` (|centre| < 1, c = 1 - |centre|²
// given apart so that it keeps its digits):
//
//   q = centre + ρ (cos ψ, sin ψ),  0 <= ρ <= s(ψ) (the distance to the circle),
//   dω = dq / z = ρ dρ dψ / z,  z² = 1 - |q|² = (s - ρ)(ρ - s₂),
//
// s₂ < 0 the other root of |centre + ρ d| = 1. The substitution ρ = s·τ(2 - τ) turns the
// 1/sqrt(s - ρ) of the rim into a smooth integrand: ρ dρ / z = 2 ρ sqrt(s) dτ /
// sqrt(ρ - s₂). Panels in τ shrink geometrically towards the centre, where the lobes
// peak; the angular integral is adaptive, so a lobe narrow in ψ is resolved as well.
// The same rays from the centre are the rays of the radial warp T, but nothing here
// calls warp.h: the density is only sampled.
template <class F, class ToDirection>
QuadEstimate integrateDisk(const F& f, Vec2<double> centre, double c,
                           const ToDirection& toDirection, const DiskQuadOptions& o = {}) {
  int64_t evals = 0;
  double innerErr = 0;
  auto ray = [&](double psi) {
    const Vec2<double> d(std::cos(psi), std::sin(psi));
    const double beta = glm::dot(centre, d);
    const double root = std::sqrt(beta * beta + c);
    const double s = beta > 0 ? c / (beta + root) : root - beta;  // positive root
    const double s2 = -beta - root;                               // negative root
    auto g = [&](double tau) {
      const double rho = s * tau * (2 - tau);
      const double zz = s * mdf::sqr(1 - tau) * (rho - s2);  // (s - ρ)(ρ - s₂)
      const Vec2<double> q = centre + rho * d;
      const double value = f(toDirection(q, std::sqrt(zz)));
      return value == 0 ? 0.0 : value * 2 * rho * std::sqrt(s) / std::sqrt(rho - s2);
    };
    std::vector<double> breaks = geometricBreaks(1.0, 0.5, o.radialPanels);
    if (o.kinkRho > 0 && o.kinkRho < s) {
      const double tauKink = 1 - std::sqrt(1 - o.kinkRho / s);  // ρ = s τ (2 - τ)
      addCluster(breaks, tauKink, 0.25 * tauKink, 0.0, 1.0);
    }
    const QuadResult r = integrateAdaptive(g, breaks, 1e-300, o.innerRel, o.maxIntervals);
    evals += r.evaluations;
    innerErr = std::max(innerErr, r.error);
    return r.value;
  };
  std::vector<double> angles = uniformBreaks(0, kTwoPi, o.anglePanels);
  if (o.kinkRho > 0) {
    const double psi = std::fmod(o.kinkPsi + 2 * kTwoPi, kTwoPi);
    addCluster(angles, psi, mdf::kPi<double> / o.anglePanels, 0.0, kTwoPi);
  }
  const QuadResult r = integrateAdaptive(ray, angles, o.absTol, o.relTol, o.maxIntervals);
  return {r.value, r.error + kTwoPi * innerErr, evals};
}

// Over the base hemisphere (h.z >= 0), about the disk point centre.
template <class F>
QuadEstimate integrateBaseHemisphere(const F& f, Vec2<double> centre, double c,
                                     const DiskQuadOptions& o = {}) {
  return integrateDisk(
      f, centre, c, [](Vec2<double> q, double z) { return Vec3<double>(q.x, q.y, z); }, o);
}

// Over the hemisphere about the unit vector n (h·n >= 0), about n itself.
template <class F>
QuadEstimate integrateHemisphereAbout(const F& f, Vec3<double> n, const DiskQuadOptions& o = {}) {
  const Basis basis(n);
  return integrateDisk(
      f, Vec2<double>(0, 0), 1.0,
      [&](Vec2<double> q, double z) { return q.x * basis.e1 + q.y * basis.e2 + z * basis.m; }, o);
}

// ---------------------------------------------------------------------------------------
// Chi-square goodness of fit, after pbrt-v4 (src/pbrt/util/math.cpp ChiSquareTest and
// src/pbrt/bsdfs_test.cpp): cells sorted by expected count, those under minExpected
// pooled into one cell, dof = cells - 1.

// Regularised upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) (series for x < a + 1, Lentz's
// continued fraction otherwise; Numerical Recipes, section 6.2).
inline double upperIncompleteGammaQ(double a, double x) {
  if (x <= 0) return 1.0;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1.0 / a, term = sum, ap = a;
    for (int n = 0; n < 100000; ++n) {
      ap += 1;
      term *= x / ap;
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - lg);
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}

// P(χ²_dof >= x).
inline double chiSquarePValue(double x, int dof) {
  return upperIncompleteGammaQ(0.5 * dof, 0.5 * x);
}

struct ChiSquareResult {
  double statistic = 0;
  int dof = 0;
  double pValue = 0;
  double observedWhereNoneExpected = 0;  // samples in cells of expected count 0
};

inline ChiSquareResult chiSquareTest(const std::vector<double>& observed,
                                     const std::vector<double>& expected, double minExpected = 5) {
  std::vector<size_t> order(observed.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return expected[a] < expected[b]; });
  ChiSquareResult r;
  double pooledObs = 0, pooledExp = 0;
  int pooledCells = 0, cells = 0;
  for (size_t i : order) {
    if (expected[i] == 0) {
      r.observedWhereNoneExpected += observed[i];
    } else if (expected[i] < minExpected) {
      pooledObs += observed[i];
      pooledExp += expected[i];
      ++pooledCells;
    } else if (pooledExp > 0 && pooledExp < minExpected) {
      // Keep pooling until the pooled cell is large enough (pbrt-v4 does the same).
      pooledObs += observed[i];
      pooledExp += expected[i];
      ++pooledCells;
    } else {
      r.statistic += mdf::sqr(observed[i] - expected[i]) / expected[i];
      ++cells;
    }
  }
  if (pooledCells > 0) {
    r.statistic += mdf::sqr(pooledObs - pooledExp) / pooledExp;
    ++cells;
  }
  r.dof = cells - 1;
  r.pValue = chiSquarePValue(r.statistic, r.dof);
  return r;
}

// ---------------------------------------------------------------------------------------
// Random numbers: fixed seeds, so that every run draws the same points.

struct Rng {
  std::mt19937_64 engine;
  explicit Rng(uint64_t seed) : engine(seed) {}
  double uniform(double lo = 0, double hi = 1) {
    return std::uniform_real_distribution<double>(lo, hi)(engine);
  }
  // A uniform point of the disk of radius rMax (by rejection: no warp involved).
  Vec2<double> disk(double rMax = 1) {
    for (;;) {
      const Vec2<double> p(uniform(-1, 1), uniform(-1, 1));
      if (p.x * p.x + p.y * p.y < 1) return rMax * p;
    }
  }
};

}  // namespace mdftest
