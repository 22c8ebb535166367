// Disk warps that move the peak of the MDF to the perturbed normal.
//
// - The radial warp T of Kang 2010, eq. 3 and eq. 4 (MATH.md section 4), and the
//   Jacobian of its push-forward (MATH.md section 5, "mdf-jacobian").
// - The Möbius disk automorphism (MATH.md section 6, "mobius").
//
// All points are disk points of unit vectors in the base tangent frame.
#pragma once

#include <cmath>
#include <limits>

#include "mdf/disk.h"
#include "mdf/vec.h"

namespace mdf {

// The tilt of a perturbed normal ñ: its disk point Δ = (ñ.x, ñ.y), c = ñ.z² = 1 - |Δ|² and
// nz = ñ.z. c is kept apart because 1 - dot(Δ, Δ) loses every digit as |Δ| → 1 (MATH.md
// section 1); nz because nmap and the BRDF need ñ itself at every evaluation.
// Invariant: |Δ| < 1 (to rounding), c > 0, nz = sqrt(c) (to rounding). Tilt{Δ, c} fills
// nz; a c that is 1 - |Δ|² only to a few ulps of the inputs (a normal stored in float) is
// fine: the variants guard the points where that would put a height above 1.
template <class T>
struct Tilt {
  Vec2<T> delta{T(0), T(0)};
  T c = T(1);
  T nz = std::sqrt(c);

  // The smallest c fromNormal() gives, that of |Δ| = 1 - 1e-7, the most extreme tilt of
  // MATH.md section 8. A horizontal normal (ñ.z = 0) has no tilt in this sense (c = 0:
  // the warps divide by c, ShadingFrame by sqrt(ñ.y² + c), which is 0 for ñ = (±1, 0, 0));
  // it is moved up to that tilt, in its own azimuth.
  static constexpr T kMinC = T(2e-7 - 1e-14);

  // From a unit normal (tangent space). Normals with ñ.z² < kMinC (horizontal or below
  // the horizon by rounding) are raised to c = kMinC with their azimuth kept; a normal
  // with no azimuth and ñ.z <= 0 (which no normal map holds) gives the flat tilt.
  static Tilt fromNormal(Vec3<T> n) {
    if (n.z > T(0) && n.z * n.z >= kMinC) return Tilt{Vec2<T>(n.x, n.y), n.z * n.z, n.z};
    const T r = std::hypot(n.x, n.y);
    if (!(r > T(0))) return Tilt{};
    Vec2<T> d = Vec2<T>(n.x, n.y) * (std::sqrt(T(1) - kMinC) / r);
    Tilt t = fromDelta(d);
    while (!(t.c >= T(0.5) * kMinC)) {  // float rounding of d put |Δ| too close to 1
      d *= T(1) - std::numeric_limits<T>::epsilon();
      t = fromDelta(d);
    }
    return t;
  }
  // From a disk point |Δ| < 1; c = 1 - |Δ|² to the last bits of T. (1 - r)(1 + r) with
  // r = |Δ| rounded loses eps / (1 - r) of c (6e-4 in float at |Δ| = 1 - 1e-4), and the
  // warps rely on c = 1 - |Δ|². Here the squares are split exactly, x² = hx + lx (fma),
  // and the two subtractions keep their rounding errors (Knuth's TwoSum), so c is
  // 1 - |Δ|² rounded once more, whatever the size of c.
  static Tilt fromDelta(Vec2<T> d) {
    const T hx = d.x * d.x, lx = std::fma(d.x, d.x, -hx);
    const T hy = d.y * d.y, ly = std::fma(d.y, d.y, -hy);
    auto twoDiff = [](T a, T b, T& err) {  // a - b = s + err exactly
      const T s = a - b;
      const T bb = s - a;
      err = (a - (s - bb)) - (b + bb);
      return s;
    };
    T e1, e2;
    const T s1 = twoDiff(T(1), hx, e1);
    const T s2 = twoDiff(s1, hy, e2);
    const T c = s2 + ((e1 + e2) - (lx + ly));
    return Tilt{d, c, std::sqrt(c)};
  }
  Vec3<T> normal() const { return Vec3<T>(delta.x, delta.y, nz); }
};

// T(p; Δ) = p + (1 - |p|)·Δ (eq. 3 with |RC| = 1): 0 goes to Δ, the circle stays put,
// each radius [0, R] maps linearly onto the segment [Δ, R].
template <class T>
Vec2<T> radialWarp(Vec2<T> p, const Tilt<T>& tilt) {
  return p + (T(1) - std::hypot(p.x, p.y)) * tilt.delta;
}

// T⁻¹ reduced to what the variants need (no det J_T: mdf does not use it).
template <class T>
struct RadialPreimageCore {
  Vec2<T> p;  // T⁻¹(q)
  T t;        // |p| = |v|/s, clamped to <= 1 (q on the rim by rounding stays on the circle)
  T tRaw;     // the same before the clamp: R' = Δ + v/tRaw is on the circle
  T ell;      // ℓ = |v|², v = q - Δ
  T dist2;    // s², s the distance from Δ to the circle along v; only where ℓ < kTinyEll

  bool atDelta() const { return ell == T(0) && dist2 == T(0); }  // q = Δ, p = 0
};

namespace detail {
// Below this ℓ = |q - Δ|² (q within ~1e-12 of Δ in float, 1e-138 in double), β², cℓ and t²
// lose their digits or flush to 0 in the unnormalised form of T⁻¹.
template <class T>
inline constexpr T kTinyEll = std::numeric_limits<T>::min() / (std::numeric_limits<T>::epsilon() *
                                                               std::numeric_limits<T>::epsilon());
}  // namespace detail

// T⁻¹(q; Δ) by eq. 4 in the form without normalising d (MATH.md section 4):
// v = q - Δ, β = Δ·v, ℓ = v·v, ρ = sqrt(β² + cℓ);
// t = (β + ρ)/c for β > 0, ℓ/(ρ - β) otherwise (the root that never subtracts two
// nearly equal numbers); T⁻¹(q) = q - (1 - t)·Δ. One square root, one division.
// Where ℓ < kTinyEll the normalised form of MATH.md section 4 is used, which depends on
// the direction of v only: s = c/(β̂ + sqrt(β̂² + c)) or sqrt(β̂² + c) - β̂ with
// β̂ = Δ·v/|v|, t = |v|/s.
namespace detail {
// The normalised form of T⁻¹ where ℓ < kTinyEll (q within a few ulps of Δ): out of line
// and marked cold, so that its hypot and three divisions stay out of the hot path.
template <class T>
[[gnu::noinline, gnu::cold]] RadialPreimageCore<T> radialPreimageTiny(Vec2<T> q, Vec2<T> v, T ell,
                                                                      const Tilt<T>& tilt) {
  if (v.x == T(0) && v.y == T(0)) return {Vec2<T>(0, 0), T(0), T(0), T(0), T(0)};
  const T len = std::hypot(v.x, v.y);
  const T b = (tilt.delta.x * (v.x / len) + tilt.delta.y * (v.y / len));
  const T root = std::sqrt(b * b + tilt.c);
  const T dist = b > T(0) ? tilt.c / (b + root) : root - b;  // Δ to the circle along v
  const T tRaw = len / dist;
  const T t = tRaw > T(1) ? T(1) : tRaw;
  return {q - (T(1) - t) * tilt.delta, t, tRaw, ell, dist * dist};
}
}  // namespace detail

template <class T>
[[gnu::always_inline]] inline RadialPreimageCore<T> radialPreimage(Vec2<T> q, const Tilt<T>& tilt) {
  const Vec2<T> v = q - tilt.delta;
  const T ell = v.x * v.x + v.y * v.y;
  // ℓ = 0 with v != 0 only by underflow, so v = 0 is among the tiny cases.
  if (ell < detail::kTinyEll<T>) [[unlikely]]
    return detail::radialPreimageTiny(q, v, ell, tilt);
  const T beta = tilt.delta.x * v.x + tilt.delta.y * v.y;
  const T rho = std::sqrt(beta * beta + tilt.c * ell);
  const T tRaw = beta > T(0) ? (beta + rho) / tilt.c : ell / (rho - beta);
  const T t = tRaw > T(1) ? T(1) : tRaw;  // q on the rim by rounding: stay on the circle
  return {q - (T(1) - t) * tilt.delta, t, tRaw, ell, T(0)};
}

// The result of T⁻¹ with what the Jacobian needs, computed once.
template <class T>
struct RadialPreimage {
  Vec2<T> p;   // T⁻¹(q)
  T t;         // |p|, exact from the construction (not recomputed from p)
  T det;       // det J_T(p) = 1 - p̂·Δ, in a form without cancellation
  T c = T(1);  // c = 1 - |Δ|² of the tilt, for radialJacobianFactor()
};

// T⁻¹(q; Δ) (radialPreimage()) with det J_T.
// det J_T = 1 - R'·Δ with R' = Δ + v/t on the circle; |R' - Δ|² = 1 - 2R'·Δ + |Δ|² gives
// det = (ℓ/t² + c)/2, which stays accurate as |Δ| → 1 where 1 - R'·Δ cancels.
// At q = Δ (p = 0) the Jacobian depends on the direction; det = 1 (its value across
// Δ, and the mean over directions of 1 - p̂·Δ) is returned. det is taken before t is
// clamped: R' = Δ + v/t is on the circle only for the unclamped t. (A q a rounding error
// outside the disk otherwise got det = (ℓ + c)/2, off by 1e-4 in float next to the rim in
// the direction of Δ, where det is small.) Where ℓ < kTinyEll, det = (s² + c)/2.
template <class T>
RadialPreimage<T> inverseRadialWarp(Vec2<T> q, const Tilt<T>& tilt) {
  const RadialPreimageCore<T> pre = radialPreimage(q, tilt);
  if (pre.atDelta()) return {pre.p, T(0), T(1), tilt.c};
  const T s2 = pre.ell < detail::kTinyEll<T> ? pre.dist2 : pre.ell / (pre.tRaw * pre.tRaw);
  return {pre.p, pre.t, T(0.5) * (s2 + tilt.c), tilt.c};
}

// Jacobian factor of the push-forward of D through T (MATH.md section 5):
// D_J(q) = D(p) · J with J = (q.z / p.z) / det J_T(p). With t = |p|, q = T(p) and
// R'·Δ = 1 - det:
//   1 - |q|² = (1 - t)(2t·det + (1 - t)c),   1 - |p|² = (1 - t)(1 + t),
// so (q.z/p.z)² = (2t·det + (1 - t)c)/(1 + t), a sum of terms >= 0 that tends to det at
// the rim (J → 1/sqrt(det)) and to c at q = Δ. q.z and p.z taken apart would give 0/0
// near the rim, and J = 0 on it where rounding leaves t just under 1 and |q| at 1.
template <class T>
T radialJacobianFactor(const RadialPreimage<T>& pre) {
  const T ratio2 = (T(2) * pre.t * pre.det + (T(1) - pre.t) * pre.c) / (T(1) + pre.t);
  return std::sqrt(ratio2) / pre.det;
}

// The same factor from radialPreimage() with one square root and one division, what the
// mdf-jacobian variant evaluates. With det = (S + c)/2, S = s² = ℓ/t², the factor above is
// J = 2 sqrt((tS + c)(1 + t)) / ((1 + t)(S + c)); multiplied through by t² (S t² = ℓ):
//   J = 2t · sqrt(t (ℓ + c t)(1 + t)) / ((1 + t)(ℓ + c t²)),
// sums of terms >= 0 only, as above: no cancellation at the rim or next to Δ. Where
// ℓ < kTinyEll, or t > 1 (q outside the disk by rounding), the first form, with s² from the
// normalised T⁻¹ or the unclamped t and q.z/p.z at the clamped t; at q = Δ, J = sqrt(c).
namespace detail {
// The rare cases of radialJacobianFactor() below, out of line and cold.
template <class T>
[[gnu::noinline, gnu::cold]] T radialJacobianFactorRare(const RadialPreimageCore<T>& pre,
                                                        const Tilt<T>& tilt) {
  if (pre.atDelta()) return tilt.nz;
  // q a rounding error outside the disk (t > 1, by up to eps/c relative where c is
  // small): q.z/p.z is taken at the clamped t = 1, as in the det form, and only s² from
  // the unclamped one (R' on the circle). Rare: one more division there.
  const T c = tilt.c, t = pre.tRaw;
  const T s2 = pre.ell < kTinyEll<T> ? pre.dist2 : pre.ell / (t * t);
  const T tc = pre.t, onePlusTc = T(1) + tc;
  return T(2) * std::sqrt((tc * s2 + c) * onePlusTc) / (onePlusTc * (s2 + c));
}
}  // namespace detail

template <class T>
[[gnu::always_inline]] inline T radialJacobianFactor(const RadialPreimageCore<T>& pre,
                                                     const Tilt<T>& tilt) {
  const T c = tilt.c, t = pre.tRaw;
  // q = Δ has ℓ = 0, so it is among the rare cases.
  if (pre.ell < detail::kTinyEll<T> || t > T(1)) [[unlikely]]
    return detail::radialJacobianFactorRare(pre, tilt);
  const T onePlusT = T(1) + t;
  return T(2) * t * std::sqrt(t * (pre.ell + c * t) * onePlusT) /
         (onePlusT * (pre.ell + c * t * t));
}

namespace detail {
// Complex product and quotient on Vec2 (x = real part, y = imaginary part).
template <class T>
Vec2<T> cmul(Vec2<T> a, Vec2<T> b) {
  return Vec2<T>(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}
template <class T>
Vec2<T> cdiv(Vec2<T> a, Vec2<T> b) {
  const T n = b.x * b.x + b.y * b.y;
  return Vec2<T>((a.x * b.x + a.y * b.y) / n, (a.y * b.x - a.x * b.y) / n);
}
template <class T>
Vec2<T> conj(Vec2<T> a) {
  return Vec2<T>(a.x, -a.y);
}

// The denominators of M and M⁻¹ from their numerators u = z + a and v = w - a:
//   1 + ā z = (c + a·u) + i (a × u),   1 - ā w = (c - a·v) - i (a × v),
// with a × u = a.x u.y - a.y u.x. Written as 1 ± a·z they cancel catastrophically where
// |a| → 1 and z → ∓â (in float, 1 - ā w rounds to 0 on the rim at |Δ| = 1 - 1e-7 and
// M⁻¹ returns ±inf); in this form the real part is >= (1 - |a|) and is computed from
// c = 1 - |a|², which Tilt keeps to full precision.
template <class T>
Vec2<T> mobiusDenominator(Vec2<T> u, const Tilt<T>& tilt) {
  const Vec2<T> a = tilt.delta;
  return Vec2<T>(tilt.c + (a.x * u.x + a.y * u.y), a.x * u.y - a.y * u.x);
}
template <class T>
Vec2<T> inverseMobiusDenominator(Vec2<T> v, const Tilt<T>& tilt) {
  const Vec2<T> a = tilt.delta;
  return Vec2<T>(tilt.c - (a.x * v.x + a.y * v.y), -(a.x * v.y - a.y * v.x));
}
// Both maps take the closed disk onto itself, but rounding can land a result a few ulps
// outside it where |Δ| → 1, and M has its pole just outside the circle at -1/ā: feeding
// such a point back (M(M⁻¹(w)) in float at |Δ| = 1 - 1e-7) returned 1.7e7. Results are
// therefore put back on the circle.
template <class T>
Vec2<T> clampToDisk(Vec2<T> p) {
  const T r2 = p.x * p.x + p.y * p.y;
  return r2 > T(1) ? p / std::sqrt(r2) : p;
}
}  // namespace detail

// M(z) = (z + a)/(1 + ā z), a = Δ: 0 goes to Δ, the circle to itself, smooth and conformal.
template <class T>
Vec2<T> mobiusWarp(Vec2<T> z, const Tilt<T>& tilt) {
  const Vec2<T> u = z + tilt.delta;
  return detail::clampToDisk(detail::cdiv(u, detail::mobiusDenominator(u, tilt)));
}

// M⁻¹(w) = (w - a)/(1 - ā w).
template <class T>
Vec2<T> inverseMobiusWarp(Vec2<T> w, const Tilt<T>& tilt) {
  const Vec2<T> v = w - tilt.delta;
  return detail::clampToDisk(detail::cdiv(v, detail::inverseMobiusDenominator(v, tilt)));
}

// The preimage under M with the density factor of MATH.md section 6,
// D_M(q) = D(p) · (q.z/p.z) · |dM⁻¹/dq|². With k = |1 - ā q| and the identity
// 1 - |M⁻¹(q)|² = c (1 - |q|²) / k², p.z/q.z = sqrt(c)/k and |dM⁻¹/dq|² = c²/k⁴, so the
// factor is (c/k²)^(3/2): no 0/0 at the rim. One division (1/k²) and one square root.
template <class T>
struct MobiusPreimage {
  Vec2<T> p;  // M⁻¹(q)
  T pz;       // z of the unit vector over p, from the identity above, at most 1
  T factor;   // (q.z/p.z)·|dM⁻¹/dq|²
};

// q.z is the z of the unit vector over q (the caller's h.z). The identity holds for
// c = 1 - |Δ|²; a tilt whose c is that only to the rounding of a stored normal (c = ñ.z²
// with ñ in float) can give p.z a little above 1 where c is itself a few ulps of 1 (|Δ|
// → 1, q beside Δ): log p.z > 0 then made D_M = inf for a narrow lobe. p.z is therefore
// capped at 1 (the pole), where the exponent of D can do no harm.
template <class T>
MobiusPreimage<T> inverseMobiusWarpWithJacobian(Vec2<T> q, T qz, const Tilt<T>& tilt) {
  const Vec2<T> v = q - tilt.delta;
  const Vec2<T> den = detail::inverseMobiusDenominator(v, tilt);
  const T invK2 = T(1) / (den.x * den.x + den.y * den.y);
  const Vec2<T> p((v.x * den.x + v.y * den.y) * invK2, (v.y * den.x - v.x * den.y) * invK2);
  const T s2 = tilt.c * invK2;  // (p.z/q.z)²
  const T s = std::sqrt(s2);
  const T pz = s * qz;
  return {p, pz < T(1) ? pz : T(1), s2 * s};
}

template <class T>
MobiusPreimage<T> inverseMobiusWarpWithJacobian(Vec2<T> q, const Tilt<T>& tilt) {
  return inverseMobiusWarpWithJacobian(q, diskZ(q), tilt);
}

}  // namespace mdf
