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

// The tilt of a perturbed normal ñ: its disk point Δ = (ñ.x, ñ.y) and c = ñ.z² = 1 - |Δ|².
// c is kept apart because 1 - dot(Δ, Δ) loses every digit as |Δ| → 1 (MATH.md section 1).
// Invariant: |Δ| < 1, c > 0.
template <class T>
struct Tilt {
  Vec2<T> delta{T(0), T(0)};
  T c = T(1);

  // From a unit normal with n.z > 0 (tangent space).
  static Tilt fromNormal(Vec3<T> n) { return Tilt{Vec2<T>(n.x, n.y), n.z * n.z}; }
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
    return Tilt{d, s2 + ((e1 + e2) - (lx + ly))};
  }
  Vec3<T> normal() const { return Vec3<T>(delta.x, delta.y, std::sqrt(c)); }
};

// T(p; Δ) = p + (1 - |p|)·Δ (eq. 3 with |RC| = 1): 0 goes to Δ, the circle stays put,
// each radius [0, R] maps linearly onto the segment [Δ, R].
template <class T>
Vec2<T> radialWarp(Vec2<T> p, const Tilt<T>& tilt) {
  return p + (T(1) - std::hypot(p.x, p.y)) * tilt.delta;
}

// The result of T⁻¹ with what the Jacobian needs, computed once.
template <class T>
struct RadialPreimage {
  Vec2<T> p;   // T⁻¹(q)
  T t;         // |p|, exact from the construction (not recomputed from p)
  T det;       // det J_T(p) = 1 - p̂·Δ, in a form without cancellation
  T c = T(1);  // c = 1 - |Δ|² of the tilt, for radialJacobianFactor()
};

// T⁻¹(q; Δ) by eq. 4 in the form without normalising d (MATH.md section 4):
// v = q - Δ, β = Δ·v, ℓ = v·v, ρ = sqrt(β² + cℓ);
// t = (β + ρ)/c for β > 0, ℓ/(ρ - β) otherwise (the root that never subtracts two
// nearly equal numbers); T⁻¹(q) = q - (1 - t)·Δ.
// det J_T = 1 - R'·Δ with R' = Δ + v/t on the circle; |R' - Δ|² = 1 - 2R'·Δ + |Δ|² gives
// det = (ℓ/t² + c)/2, which stays accurate as |Δ| → 1 where 1 - R'·Δ cancels.
// At q = Δ (p = 0) the Jacobian depends on the direction; det = 1 (its value across
// Δ, and the mean over directions of 1 - p̂·Δ) is returned.
// Where ℓ nears the underflow threshold (q within ~1e-12 of Δ in float, 1e-138 in double)
// β², cℓ and t² lose their digits or flush to 0 (det = ℓ/0 = inf, then NaN in D_J): there
// the normalised form of MATH.md section 4 is used, which depends on the direction of v
// only: s = c/(β̂ + sqrt(β̂² + c)) or sqrt(β̂² + c) - β̂ with β̂ = Δ·v/|v|, t = |v|/s.
template <class T>
RadialPreimage<T> inverseRadialWarp(Vec2<T> q, const Tilt<T>& tilt) {
  const Vec2<T> v = q - tilt.delta;
  const T ell = v.x * v.x + v.y * v.y;
  if (v.x == T(0) && v.y == T(0)) return {Vec2<T>(0, 0), T(0), T(1), tilt.c};
  constexpr T kTiny = std::numeric_limits<T>::min() /
                      (std::numeric_limits<T>::epsilon() * std::numeric_limits<T>::epsilon());
  T t, det;
  if (ell < kTiny) {
    const T len = std::hypot(v.x, v.y);
    const T b = (tilt.delta.x * (v.x / len) + tilt.delta.y * (v.y / len));
    const T root = std::sqrt(b * b + tilt.c);
    const T dist = b > T(0) ? tilt.c / (b + root) : root - b;  // Δ to the circle along v
    t = len / dist;
    det = T(0.5) * (dist * dist + tilt.c);
  } else {
    const T beta = tilt.delta.x * v.x + tilt.delta.y * v.y;
    const T rho = std::sqrt(beta * beta + tilt.c * ell);
    t = beta > T(0) ? (beta + rho) / tilt.c : ell / (rho - beta);
    // det before t is clamped: R' = Δ + v/t is on the circle only for the unclamped t. (A
    // q a rounding error outside the disk otherwise got det = (ℓ + c)/2, off by 1e-4 in
    // float next to the rim in the direction of Δ, where det is small.)
    det = T(0.5) * (ell / (t * t) + tilt.c);
  }
  if (t > T(1)) t = T(1);  // q on the rim by rounding: stay on the circle
  const Vec2<T> p = q - (T(1) - t) * tilt.delta;
  return {p, t, det, tilt.c};
}

// Jacobian factor of the push-forward of D through T (MATH.md section 5):
// D_J(q) = D(p) · J with J = (q.z / p.z) / det J_T(p). With t = |p|, q = T(p) and
// R'·Δ = 1 - det:
//   1 - |q|² = (1 - t)(2t·det + (1 - t)c),   1 - |p|² = (1 - t)(1 + t),
// so (q.z/p.z)² = (2t·det + (1 - t)c)/(1 + t), a sum of terms >= 0 that tends to det at
// the rim (J → 1/sqrt(det)) and to c at q = Δ. Taking q.z and p.z apart instead gave 0/0
// near the rim, and J = 0 on it where rounding left t just under 1 and |q| at 1.
// q is not needed any more; the parameter stays for the callers.
template <class T>
T radialJacobianFactor([[maybe_unused]] Vec2<T> q, const RadialPreimage<T>& pre) {
  const T ratio2 = (T(2) * pre.t * pre.det + (T(1) - pre.t) * pre.c) / (T(1) + pre.t);
  return std::sqrt(ratio2) / pre.det;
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
// 1 - |M⁻¹(q)|² = c (1 - |q|²) / k², q.z/p.z = k/sqrt(c) and |dM⁻¹/dq|² = c²/k⁴, so the
// factor is c^(3/2)/k³: no 0/0 at the rim.
template <class T>
struct MobiusPreimage {
  Vec2<T> p;  // M⁻¹(q)
  T pz;       // z of the unit vector over p, from the identity above
  T factor;   // (q.z/p.z)·|dM⁻¹/dq|²
};

template <class T>
MobiusPreimage<T> inverseMobiusWarpWithJacobian(Vec2<T> q, const Tilt<T>& tilt) {
  const Vec2<T> v = q - tilt.delta;
  const Vec2<T> den = detail::inverseMobiusDenominator(v, tilt);
  const T k = std::hypot(den.x, den.y);
  const Vec2<T> p = detail::cdiv(v, den);
  const T sc = std::sqrt(tilt.c);
  return {p, sc * diskZ(q) / k, sc * tilt.c / (k * k * k)};
}

}  // namespace mdf
