// The anisotropic GGX of glTF's KHR_materials_anisotropy (MATH.md section 11), fed from
// an Ashikhmin–Shirley lobe through the α of equal slope variance (MATH.md section 10.2):
//
//   α_t = mix(α, 1, strength²) along the anisotropy direction, α_b = α across it,
//   D = a w² / π,  a = α_t α_b,  w = a / |(α_b t·h, α_t b·h, a ñ·h)|²,
//   V = ½ / (ñ·l |(α_t t·v, α_b b·v, ñ·v)| + ñ·v |(α_t t·l, α_b b·l, ñ·l)|), clamped to [0, 1],
//   f_s = F · V · D.
//
// The frame is the extension's (MATH.md section 11): t = the anisotropy direction in the
// geometric tangent plane, b = n_geometric × t, and ñ for the n·x terms; (t, b, ñ) is not
// orthonormal where ñ tilts. The BRDF takes ñ·l, ñ·v and ñ·h clamped to [0, 1], as the
// extension's sample implementation does (MATH.md section 11, the horizon).
#pragma once

#include <algorithm>
#include <cmath>

#include "mdf/aniso.h"
#include "mdf/warp.h"

namespace mdf {

// Exponents below this are read as it (MATH.md section 10.1; libscratch's
// kMinLobeExponent, the same value).
template <class T>
inline constexpr T kGgxMinExponent = T(1.0001);

// GGX α of equal slope variance with the AS exponent e: sqrt(2 / (e - 1)), at most 1, the
// roughest lobe glTF holds (MATH.md section 10.2).
template <class T>
T ggxAlphaFromAsExponent(T e) {
  return std::min(std::sqrt(T(2) / (std::max(e, kGgxMinExponent<T>) - T(1))), T(1));
}

// A material as KHR_materials_anisotropy holds it: alphaRoughness = roughness², the
// strength in [0, 1] and the unit anisotropy direction (cos, sin of anisotropyRotation) in
// tangent space, the direction of the larger α.
template <class T>
struct GltfAnisotropy {
  T alphaRoughness = T(1);
  T strength = T(0);
  Vec2<T> direction{T(1), T(0)};

  // From the lobe's exponents (axes t and b): α per axis, roughness from the smaller,
  // strength so that mix(α_lo, 1, strength²) = α_hi, direction the rougher axis.
  static GltfAnisotropy fromLobe(const Lobe<T>& lobe) {
    const T ax = ggxAlphaFromAsExponent(lobe.ex), ay = ggxAlphaFromAsExponent(lobe.ey);
    const T lo = std::min(ax, ay), hi = std::max(ax, ay);
    GltfAnisotropy g;
    g.alphaRoughness = lo;
    g.strength = lo < T(1) ? std::sqrt(std::clamp((hi - lo) / (T(1) - lo), T(0), T(1))) : T(0);
    g.direction = ax >= ay ? Vec2<T>(T(1), T(0)) : Vec2<T>(T(0), T(1));
    return g;
  }
  // The extension's α_t (along the direction) and α_b (across it).
  T alphaT() const { return alphaRoughness + (T(1) - alphaRoughness) * (strength * strength); }
  T alphaB() const { return alphaRoughness; }
};

// The extension's frame in tangent space (MATH.md section 11): t = normalize(TBN · (d, 0))
// = (d, 0), b = n_geometric × t = (-d.y, d.x, 0), n = ñ. For ñ = z it is orthonormal.
template <class T>
struct GgxFrame {
  Vec3<T> t, b, n;

  static GgxFrame fromTilt(const Tilt<T>& tilt, Vec2<T> d) {
    const T len = std::sqrt(d.x * d.x + d.y * d.y);
    const Vec2<T> u = len > T(0) ? d / len : Vec2<T>(T(1), T(0));
    return {Vec3<T>(u.x, u.y, T(0)), Vec3<T>(-u.y, u.x, T(0)), tilt.normal()};
  }
};

// The extension's D_GGX_anisotropic from the cosines of h with t, b, ñ.
template <class T>
T ggxAnisoD(T at, T ab, T th, T bh, T nh) {
  const T a2 = at * ab;
  const Vec3<T> f(ab * th, at * bh, a2 * nh);
  const T w2 = a2 / glm::dot(f, f);
  return a2 * w2 * w2 / kPi<T>;
}

// A cosine as the extension's sample implementation takes it (glTF-Sample-Viewer's
// clampedDot, three.js's saturate): clamped to [0, 1] (MATH.md section 11, the horizon).
template <class T>
T clampedCosine(Vec3<T> a, Vec3<T> b) {
  return std::clamp(glm::dot(a, b), T(0), T(1));
}

// The extension's V_GGX_anisotropic (the height-correlated Smith term over 4 ñ·l ñ·v),
// with ñ·l and ñ·v clamped; in [0, 1] also where both are 0 (½ / 0 clamps to 1).
template <class T>
T ggxAnisoV(T at, T ab, const GgxFrame<T>& fr, Vec3<T> l, Vec3<T> v) {
  const T nl = clampedCosine(fr.n, l), nv = clampedCosine(fr.n, v);
  const T gv = nl * glm::length(Vec3<T>(at * glm::dot(fr.t, v), ab * glm::dot(fr.b, v), nv));
  const T gl = nv * glm::length(Vec3<T>(at * glm::dot(fr.t, l), ab * glm::dot(fr.b, l), nl));
  return std::clamp(T(0.5) / (gv + gl), T(0), T(1));
}

// D of the material g in the extension's frame for a unit half vector h in the base tangent
// frame; 0 where h·ñ <= 0.
template <class T>
T gltfAnisoMdf(const GltfAnisotropy<T>& g, const Tilt<T>& tilt, Vec3<T> h) {
  const GgxFrame<T> fr = GgxFrame<T>::fromTilt(tilt, g.direction);
  const T nh = glm::dot(h, fr.n);
  if (!(nh > T(0))) return T(0);
  return ggxAnisoD(g.alphaT(), g.alphaB(), glm::dot(h, fr.t), glm::dot(h, fr.b), nh);
}

// V · D (f_s without F) for l above ñ's horizon and any v, h = normalize(l + v); d
// receives D at the clamped ñ·h, which is > 0 where ñ·h <= 0 (only for v below ñ's
// horizon), unlike gltfAnisoMdf (MATH.md section 11, the horizon).
template <class T>
T gltfAnisoVD(const GltfAnisotropy<T>& g, const Tilt<T>& tilt, Vec3<T> l, Vec3<T> v, Vec3<T> h,
              T& d) {
  const GgxFrame<T> fr = GgxFrame<T>::fromTilt(tilt, g.direction);
  const T at = g.alphaT(), ab = g.alphaB();
  d = ggxAnisoD(at, ab, glm::dot(h, fr.t), glm::dot(h, fr.b), clampedCosine(h, fr.n));
  return d * ggxAnisoV(at, ab, fr, l, v);
}

}  // namespace mdf
