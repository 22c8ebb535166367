// PROTOTYPE, not libmdf: rewritten copies of deformedMdf's nmap, aniso, mdf,
// mdf-jacobian and mobius branches (libmdf/include/mdf/variants.h, warp.h, aniso.h),
// to measure what the changes proposed in docs/benchmarks.md ("What to change") would
// gain. bench/proto_mdf.cpp times them and checks their accuracy against libmdf in long
// double. Nothing outside bench/ uses this file; libmdf is the reference.
//
// The changes, each one of the recommendations:
//  R1  the lobe's normalisation log N (two log1p and a log) computed once per lobe
//      (LobeTerms), not at every call;
//  R2  exp() guarded below the underflow threshold: glibc's exp/expf take an errno
//      slow path for results that round to 0 (values unchanged: those are 0 anyway);
//  R3  L(u) = log(z)/u from w = z² alone, as -0.5·log(w)/(w - 1) (Kahan's log1p trick:
//      w - 1 is exact, so log(w)/(w - 1) is evaluated at a consistent pair and keeps
//      full relative precision near the pole). One log, no log1p, no branch on u, and
//      no sqrt for p.z in mdf: w = (1 - t)(1 + t) directly;
//  R4  (tried, no gain) the two roots of T⁻¹ chosen by a branch-free select;
//  R5  q.z taken from h.z (the caller has it) instead of diskZ(q) = hypot + sqrt, and
//      p.z not computed twice (mdf-jacobian);
//  R6  the Möbius factor c^(3/2)/k³ and p.z from one division and one sqrt
//      (invN = 1/|1 - ā q|², s = sqrt(c·invN): w = s²·q.z², factor = s³);
//  R7  the tilt carries ñ.z = sqrt(c) (Tilt::fromNormal has it for free), so nmap
//      does not take a sqrt per call;
//  R9  T⁻¹ returns p, t and ℓ only: the Jacobian's det (a division) is computed by
//      mdf-jacobian alone, not by every caller of inverseRadialWarp.
#pragma once

#include <cmath>
#include <limits>

#include "mdf/variants.h"


namespace proto {

using mdf::Vec2;
using mdf::Vec3;

template <class T>
struct LobeTerms {  // R1
  T ex, ey, logNorm;
  static LobeTerms from(mdf::Lobe<T> l) { return {l.ex, l.ey, mdf::logNormalization(l)}; }
};

template <class T>
struct Tilt {  // R7
  Vec2<T> delta;
  T c, nz;  // c = ñ.z², nz = ñ.z
  static Tilt from(const mdf::Tilt<T>& t) { return {t.delta, t.c, std::sqrt(t.c)}; }
};

// Which of R1..R3 are applied (the others are structural and always on), so that
// proto_mdf can attribute the gain step by step; kAll is the proposal.
enum : unsigned { kR1 = 1, kR2 = 2, kR3 = 4, kAll = 7 };

// R1 off: log N at every call, as libmdf does.
template <unsigned F, class T>
T logNorm(const LobeTerms<T>& lobe) {
  if constexpr ((F & kR1) != 0) return lobe.logNorm;
  return mdf::logNormalization(mdf::Lobe<T>{lobe.ex, lobe.ey});
}

// R2: below this exp(x) rounds to 0 (half the smallest subnormal); glibc's exp/expf
// report the underflow through errno on a slow path.
template <class T>
constexpr T kExpZero = sizeof(T) == sizeof(float) ? T(-103.972084f) : T(-745.1332191019412);

template <unsigned F, class T>
T expOrZero(T x) {
  if constexpr ((F & kR2) != 0) return x < kExpZero<T> ? T(0) : std::exp(x);
  return std::exp(x);
}

// R3: L = log(z)/u with w = z² and u = 1 - w; L(0) = -1/2. w = 0 gives -inf.
template <class T>
T logZOverUFromW(T w) {
  if (w == T(1)) return T(-0.5);
  return T(-0.5) * std::log(w) / (w - T(1));
}

// log D at the disk point (x, y) whose unit vector has z² = w. R3 off: libmdf's
// logZOverU(u, z), which needs z = sqrt(w) and u = x² + y².
template <unsigned F, class T>
T logAniso(const LobeTerms<T>& lobe, T x, T y, T w) {
  const T weight = lobe.ex * x * x + lobe.ey * y * y;
  const T ln = logNorm<F>(lobe);
  if (weight == T(0)) return ln;
  if constexpr ((F & kR3) != 0) {
    return ln + weight * logZOverUFromW(w);
  } else {
    const T z = std::sqrt(w);
    if (z <= T(0)) return -INFINITY;
    return ln + weight * mdf::logZOverU(x * x + y * y, z);
  }
}

template <unsigned F = kAll, class T>
T aniso(const LobeTerms<T>& lobe, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  return expOrZero<F>(logAniso<F>(lobe, h.x, h.y, h.z * h.z));
}

template <unsigned F = kAll, class T>
T nmap(const LobeTerms<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  const T hn = h.x * tilt.delta.x + h.y * tilt.delta.y + h.z * tilt.nz;
  if (hn <= T(0)) return T(0);
  const T u = h.x * h.x + h.y * h.y;
  const T e = u > T(0) ? (lobe.ex * h.x * h.x + lobe.ey * h.y * h.y) / u
                       : T(0.5) * (lobe.ex + lobe.ey);
  const T ln = logNorm<F>(lobe);
  if (e == T(0)) return std::exp(ln);
  return expOrZero<F>(ln + e * std::log(hn));
}

// T⁻¹(q; Δ) reduced to what the variants need: p, t = |p|, and ℓ = |q - Δ|².
template <class T>
struct Preimage {
  Vec2<T> p;
  T t, ell;
};

template <class T>
Preimage<T> inverseRadial(Vec2<T> q, const Tilt<T>& tilt) {
  const T vx = q.x - tilt.delta.x, vy = q.y - tilt.delta.y;
  const T ell = vx * vx + vy * vy;
  const T beta = tilt.delta.x * vx + tilt.delta.y * vy;
  const T rho = std::sqrt(beta * beta + tilt.c * ell);
  // t = (β + ρ)/c for β > 0, ℓ/(ρ - β) otherwise: with m = ρ + |β| (no cancellation),
  // m/c or ℓ/m. (A branch-free select of the two was tried for R4 and gained nothing
  // measurable: docs/benchmarks.md.) ℓ = 0 (q = Δ) gives m = 0 and t = 0.
  const T m = rho + std::abs(beta);
  T t = beta > T(0) ? m / tilt.c : (ell == T(0) ? T(0) : ell / m);
  t = t > T(1) ? T(1) : t;
  return {q - (T(1) - t) * tilt.delta, t, ell};
}

template <unsigned F = kAll, class T>
T mdf(const LobeTerms<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  const Preimage<T> pre = inverseRadial(Vec2<T>(h.x, h.y), tilt);
  const T w = (T(1) - pre.t) * (T(1) + pre.t);  // p.z², no sqrt (R3)
  return expOrZero<F>(logAniso<F>(lobe, pre.p.x, pre.p.y, w));
}

template <unsigned F = kAll, class T>
T mdfJacobian(const LobeTerms<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  const Preimage<T> pre = inverseRadial(Vec2<T>(h.x, h.y), tilt);
  const T w = (T(1) - pre.t) * (T(1) + pre.t);
  const T d = expOrZero<F>(logAniso<F>(lobe, pre.p.x, pre.p.y, w));
  // J = (q.z/p.z)/det with det = (ℓ/t² + c)/2, i.e. 2 q.z t² / (p.z (ℓ + c t²)); at
  // q = Δ (t = 0) det = 1 and p.z = 1, J = q.z. Rim: q.z/p.z → sqrt(det). (R5)
  const T pz = std::sqrt(w);
  const T t2 = pre.t * pre.t;
  if (pre.ell == T(0)) return d * h.z;
  if (pz == T(0)) return d / std::sqrt(T(0.5) * (pre.ell / t2 + tilt.c));
  return d * (T(2) * h.z * t2 / (pz * (pre.ell + tilt.c * t2)));
}

template <unsigned F = kAll, class T>
T mobius(const LobeTerms<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  const T ax = tilt.delta.x, ay = tilt.delta.y;
  // den = 1 - ā q, p = (q - a)·conj(den)/|den|²  (R6). With v = q - a the real part of
  // den is c - a·v (libmdf's mobiusDenominator since 347fe09: 1 - a·q cancels where
  // |a| → 1), the imaginary part a.y q.x - a.x q.y.
  const T nx = h.x - ax, ny = h.y - ay;
  const T dx = tilt.c - (ax * nx + ay * ny), dy = ay * h.x - ax * h.y;
  const T invN = T(1) / (dx * dx + dy * dy);
  const T px = (nx * dx + ny * dy) * invN, py = (ny * dx - nx * dy) * invN;
  const T s2 = tilt.c * invN;  // p.z / q.z = sqrt(c)/k
  const T s = std::sqrt(s2);
  const T w = s2 * h.z * h.z;  // p.z² from 1 - |p|² = c (1 - |q|²) / k²
  return expOrZero<F>(logAniso<F>(lobe, px, py, w)) * (s2 * s);
}

template <unsigned F = kAll, class T>
T deformed(mdf::Variant v, const LobeTerms<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  switch (v) {
    case mdf::Variant::Aniso: return aniso<F>(lobe, h);
    case mdf::Variant::Nmap: return nmap<F>(lobe, tilt, h);
    case mdf::Variant::Mdf: return mdf<F>(lobe, tilt, h);
    case mdf::Variant::MdfJacobian: return mdfJacobian<F>(lobe, tilt, h);
    case mdf::Variant::Mobius: return mobius<F>(lobe, tilt, h);
    case mdf::Variant::Frame: break;  // not prototyped
  }
  return std::numeric_limits<T>::quiet_NaN();
}

}  // namespace proto
