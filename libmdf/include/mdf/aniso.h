// The Ashikhmin–Shirley anisotropic microfacet distribution (Ashikhmin & Shirley 2000;
// Kang 2010, eq. 1), in the stable form of MATH.md section 2.
//
//   D(h) = sqrt((e_x + 1)(e_y + 1)) / (2π) · h.z ^ (e_x cos²φ + e_y sin²φ)
//
// normalised over solid angle (∫ D dω = 1): it is the pdf of half-vector sampling.
#pragma once

#include <cmath>

#include "mdf/disk.h"
#include "mdf/vec.h"

namespace mdf {

// log of the normalisation sqrt((e_x + 1)(e_y + 1)) / (2π) of the lobe (e_x, e_y).
template <class T>
T logNormalization(T ex, T ey) {
  return T(0.5) * (std::log1p(ex) + std::log1p(ey)) - std::log(T(2) * kPi<T>);
}

// The two Phong-like exponents of the lobe: e_x along the tangent t (the brushing
// direction), e_y along the bitangent b. Both finite and >= 0.
//
// logNorm = log N is derived from them once, when the lobe is made (Lobe<T>{ex, ey}):
// it depends on the lobe alone, and computing it per evaluation (two log1p and a log)
// was 37–42% of the instructions of an evaluation (docs/benchmarks.md). Make a new Lobe
// rather than assigning to ex or ey, which would leave logNorm stale. (A constructor, not
// a default member initialiser reading ex and ey: GCC 12 crashes on that in a template.)
template <class T>
struct Lobe {
  T ex = T(0);
  T ey = T(0);
  T logNorm = logNormalization(T(0), T(0));

  Lobe() = default;
  Lobe(T ex_, T ey_) : ex(ex_), ey(ey_), logNorm(logNormalization(ex_, ey_)) {}
};

// log of the normalisation of the lobe (its cached logNorm).
template <class T>
T logNormalization(const Lobe<T>& lobe) {
  return lobe.logNorm;
}

// Below this x, exp(x) rounds to 0 in T (the log of half the smallest subnormal).
template <class T>
inline constexpr T kExpZeroBelow = sizeof(T) == sizeof(float) ? T(-103.972084f)
                                                              : T(-745.1332191019412);

// exp(x), with 0 returned without calling exp where the result rounds to 0 anyway
// (x < kExpZeroBelow): glibc's exp and expf report that underflow through errno on a slow
// path, taken by 20–40% of the evaluations of a narrow lobe in float. A branch, not a
// select: the skipped exp saves more than a mispredicted branch costs.
template <class T>
T expOrZero(T x) {
  return x < kExpZeroBelow<T> ? T(0) : std::exp(x);
}

// log(1 - u) for u in [0, 1) from u and w = 1 - u rounded once. It is
// log(w) + ((1 - w) - u): the second term is the rounding error of w measured against u,
// exact where w >= 1/2 (1 - w is exact there by Sterbenz's lemma, and within a factor 2
// of u), so the result keeps its relative precision up to the pole, where log(1 - u) ≈ -u
// and log(w) alone has lost every digit (tests/mdf/robustness_test.cpp: within 1.3 ulps
// of log1p from u = 1e-30, 1e-300 in double). One log, no log1p and no division: Kahan's
// form log(w)·u/(1 - w), which this replaces for aniso and nmap, had its division on the
// dependent chain after the log. Not for a w rounded otherwise: with w = (1 - t)(1 + t)
// and t < eps/2, 1 - w is eps/2 while u = t² is far smaller, and the sum cancels to 0
// (the warps keep Kahan's form, whose L is flat there). w = 0 (the rim) gives -inf.
template <class T>
T logOneMinus(T u, T w) {
  return std::log(w) + ((T(1) - w) - u);
}

// log z for the disk point with u = x² + y² and z = sqrt(1 - u) (z given by the caller,
// who often knows it to more digits than 1 - u does): ½ logOneMinus(u, 1 - u) where u is
// small or moderate, log(z) towards the rim where z carries the digits.
template <class T>
T logDiskZ(T u, T z) {
  return u < T(0.5) ? T(0.5) * logOneMinus(u, T(1) - u) : std::log(z);
}

// L(u) = log(z)/u (L(0) = -1/2): the definition of L that the GLSL series is tested
// against. The evaluations take e = weight/u and log z apart instead (a division beside
// the log rather than after it).
template <class T>
T logZOverU(T u, T z) {
  return u == T(0) ? T(-0.5) : logDiskZ(u, z) / u;
}

// log D at the disk point (x, y) whose unit vector has height z (z = h.z >= 0), as
// log N + e·log z with the exponent e = (e_x x² + e_y y²)/u, u = x² + y², and log z by
// logDiskZ(). Returns -inf where D is 0 (the horizon with a positive exponent). The
// squares are taken once, so that weight = 0 wherever u is (underflow).
template <class T>
T logAnisoMdf(const Lobe<T>& lobe, T x, T y, T z) {
  const T x2 = x * x, y2 = y * y;
  const T weight = lobe.ex * x2 + lobe.ey * y2;  // (e_x cos²φ + e_y sin²φ)·u
  if (weight == T(0)) return lobe.logNorm;       // exponent 0: h.z^0 = 1, even at z = 0
  if (z <= T(0)) return -INFINITY;
  const T u = x2 + y2;
  return lobe.logNorm + (weight / u) * logDiskZ(u, z);
}

// L(u) = log(z)/u = ½ log(w)/(1 - w) from w = z² = 1 - u alone, in Kahan's form
// -½ log(w)/(w - 1): w - 1 is exact for w in [1/2, 1], so the quotient is taken at a
// consistent pair and keeps full relative precision up to the pole (L(0) = -1/2,
// returned for w = 1). w = 0 (the rim) gives -inf. Precondition: w in [0, 1] and not a
// result that underflowed (callers pass (1 - t)(1 + t) with t <= 1, which is >= eps/2 or
// exactly 0).
// The factor -½/(w - 1) is taken apart from the log, so that the division need not
// wait for it.
template <class T>
T logZOverUFromW(T w) {
  if (w == T(1)) return T(-0.5);
  return (T(-0.5) / (w - T(1))) * std::log(w);
}

// log D at the disk point (x, y) whose unit vector has z² = w, with w taken as it comes
// (no square root), for the warps, under the precondition of logZOverUFromW(): the
// weight e_x x² + e_y y² times L(1 - w). The same value as logAnisoMdf() to rounding, and
// the faster form for the warps (docs/benchmarks.md, libmdf evaluation).
template <class T>
T logAnisoMdfFromW(const Lobe<T>& lobe, T x, T y, T w) {
  const T weight = lobe.ex * x * x + lobe.ey * y * y;
  if (weight == T(0)) return lobe.logNorm;
  return lobe.logNorm + weight * logZOverUFromW(w);
}

// D(h) for a unit vector h of the upper hemisphere; 0 below the horizon.
template <class T>
T anisoMdf(const Lobe<T>& lobe, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  return expOrZero(logAnisoMdf(lobe, h.x, h.y, h.z));
}

// D at the disk point p (the unit vector over p).
template <class T>
T anisoMdf(const Lobe<T>& lobe, Vec2<T> p) {
  return expOrZero(logAnisoMdf(lobe, p.x, p.y, diskZ(p)));
}

}  // namespace mdf
