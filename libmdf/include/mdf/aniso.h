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

// exp(x), with 0 returned without calling exp where the result rounds to 0 anyway
// (x below log of half the smallest subnormal): glibc's exp and expf report that
// underflow through errno on a slow path, taken by 20–40% of the evaluations of a
// narrow lobe in float. (A branch-free select, exp of the clamped argument, was slower:
// the skipped exp saves more than the mispredicted branch costs.)
template <class T>
T expOrZero(T x) {
  constexpr T kZeroBelow = sizeof(T) == sizeof(float) ? T(-103.972084f) : T(-745.1332191019412);
  return x < kZeroBelow ? T(0) : std::exp(x);
}

// L(u) = log(z)/u = 0.5·log1p(-u)/u from w = z² = 1 - u alone (MATH.md section 2), as
// -0.5·log(w)/(w - 1): Kahan's form of log1p. w - 1 is exact for w in [1/2, 1], so the
// quotient is taken at a consistent pair and keeps full relative precision up to the
// pole (L(0) = -1/2, returned for w = 1); one log, no log1p. w = 0 (the rim) gives -inf.
// Precondition: w in [0, 1] and not a result that underflowed (callers pass
// (1 - t)(1 + t) with t <= 1, which is >= eps/2 or exactly 0).
template <class T>
T logZOverUFromW(T w) {
  if (w == T(1)) return T(-0.5);
  return T(-0.5) * std::log(w) / (w - T(1));
}

// L(u) = log(z) / u for the disk point with u = x² + y² and z = sqrt(1 - u) (z given by
// the caller, who often knows it to more digits than 1 - u does): Kahan's log1p form
// above with w = 1 - u where u is small or moderate (no pole: L(0) = -1/2), log(z)/u
// towards the rim where z carries the digits.
template <class T>
T logZOverU(T u, T z) {
  if (u < T(0.5)) return logZOverUFromW(T(1) - u);
  return std::log(z) / u;
}

// log D at the disk point (x, y) whose unit vector has height z (z = h.z >= 0).
// Returns -inf where D is 0 (the horizon with a positive exponent).
template <class T>
T logAnisoMdf(const Lobe<T>& lobe, T x, T y, T z) {
  const T weight = lobe.ex * x * x + lobe.ey * y * y;  // (e_x cos²φ + e_y sin²φ)·u
  if (weight == T(0)) return lobe.logNorm;             // exponent 0: h.z^0 = 1, even at z = 0
  if (z <= T(0)) return -INFINITY;
  const T u = x * x + y * y;
  return lobe.logNorm + weight * logZOverU(u, z);
}

// log D at the disk point (x, y) whose unit vector has z² = w, with w taken as it comes
// (no square root): for callers that have w and not z, under the precondition of
// logZOverUFromW(). The same value as logAnisoMdf() to rounding.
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
