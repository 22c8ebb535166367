// The ways of shading a perturbed normal ñ (MATH.md section 3), behind one function that
// the CLI, the LUT baker and the reference renderer share.
//
//   aniso         D(h), the normal map ignored (Kang 2010 "Aniso", eq. 1)
//   nmap          N·(h·ñ)^(e_x cos²φ_h + e_y sin²φ_h), φ_h in the base frame (eq. 2)
//   frame         D(h') with h' = h in the frame (t', b', ñ) (offline renderers)
//   mdf           D(T⁻¹(h; Δ)), the paper's deformation (eq. 5)
//   mdf-jacobian  D pushed forward through T: a density again (MATH.md section 5)
//   mobius        D pushed forward through the Möbius warp (MATH.md section 6)
//   gltf-aniso    glTF's anisotropic GGX from the lobe, the extension's frame (MATH.md 11)
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <string_view>

#include "mdf/aniso.h"
#include "mdf/gltf_aniso.h"
#include "mdf/warp.h"

namespace mdf {

enum class Variant { Aniso, Nmap, Frame, Mdf, MdfJacobian, Mobius, GltfAniso };

inline constexpr std::array<Variant, 7> kAllVariants = {
    Variant::Aniso,       Variant::Nmap,   Variant::Frame,    Variant::Mdf,
    Variant::MdfJacobian, Variant::Mobius, Variant::GltfAniso};

// The names used on the command line, in scene files, EXR headers and GLSL.
constexpr std::string_view variantName(Variant v) {
  switch (v) {
    case Variant::Aniso:
      return "aniso";
    case Variant::Nmap:
      return "nmap";
    case Variant::Frame:
      return "frame";
    case Variant::Mdf:
      return "mdf";
    case Variant::MdfJacobian:
      return "mdf-jacobian";
    case Variant::Mobius:
      return "mobius";
    case Variant::GltfAniso:
      return "gltf-aniso";
  }
  return "?";
}

constexpr std::optional<Variant> parseVariant(std::string_view name) {
  for (Variant v : kAllVariants)
    if (variantName(v) == name) return v;
  return std::nullopt;
}

// True for the variants that integrate to 1 over solid angle and have an exact sampler
// (sampling.h). nmap and mdf are not densities; gltf-aniso, in the extension's frame,
// integrates to 1 / ñ.z projected on ñ (∫ D ñ·h dω, MATH.md section 11), not 1.
constexpr bool isDensity(Variant v) {
  return v == Variant::Aniso || v == Variant::Frame || v == Variant::MdfJacobian ||
         v == Variant::Mobius;
}

// The orthonormal frame (t', b', ñ) of the `frame` variant: t' is the tangent x made
// orthogonal to ñ (Gram–Schmidt), b' = ñ × t'. |x - (x·ñ)ñ|² = 1 - ñx² is written
// ñy² + ñz² so that it keeps its digits when ñ leans towards x. For ñ = (±1, 0, 0)
// exactly (a Tilt built with c = 0, which Tilt::fromNormal does not give) x has no part
// orthogonal to ñ; t' is then the limit of the frames of ñ → (±1, 0, 0) in the xz plane,
// (0, 0, ∓1), so that the frame stays orthonormal instead of NaN.
template <class T>
struct ShadingFrame {
  Vec3<T> t, b, n;

  static ShadingFrame fromTilt(const Tilt<T>& tilt) {
    const Vec3<T> n = tilt.normal();
    const T len2 = n.y * n.y + tilt.c;
    const Vec3<T> t = len2 > T(0) ? Vec3<T>(len2, -n.x * n.y, -n.x * n.z) / std::sqrt(len2)
                                  : Vec3<T>(T(0), T(0), n.x > T(0) ? T(-1) : T(1));
    const Vec3<T> b = glm::cross(n, t);
    return {t, b, n};
  }
  Vec3<T> toLocal(Vec3<T> v) const {
    return Vec3<T>(glm::dot(v, t), glm::dot(v, b), glm::dot(v, n));
  }
  Vec3<T> toBase(Vec3<T> v) const { return v.x * t + v.y * b + v.z * n; }
};

namespace detail {

// N·(h·ñ)^(e_x cos²φ_h + e_y sin²φ_h) (eq. 2).
template <class T>
T nmapMdf(const Lobe<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  const T hn = h.x * tilt.delta.x + h.y * tilt.delta.y + h.z * tilt.nz;
  if (hn <= T(0)) return T(0);
  const T u = h.x * h.x + h.y * h.y;
  // Exponent e_x cos²φ + e_y sin²φ; at the pole φ is undefined: take the mean.
  const T e =
      u > T(0) ? (lobe.ex * h.x * h.x + lobe.ey * h.y * h.y) / u : T(0.5) * (lobe.ex + lobe.ey);
  if (e == T(0)) return std::exp(lobe.logNorm);
  // log(h·ñ) as ½ log(1 - sin²θ), sin²θ = |h × ñ|², about ñ (the stable form of MATH.md
  // section 2 for this lobe): log(h·ñ) rounds 1 - h·ñ ≈ 1/e to eps, 6% of D in float
  // at e = 1e6, while the cross product keeps sin²θ to relative precision (and an error
  // in |h| only scales it); logOneMinus() (aniso.h) keeps it through the log. Towards
  // ñ's horizon (and should |h × ñ| reach 1, for an h a rounding error off the unit
  // sphere) it is cos θ that carries the digits.
  const Vec3<T> n = tilt.normal();
  const Vec3<T> s = glm::cross(h, n);
  const T sin2 = glm::dot(s, s);
  const T w = T(1) - sin2;
  const T logCos = hn > T(0.5) && w > T(0) ? T(0.5) * logOneMinus(sin2, w) : std::log(hn);
  return expOrZero(lobe.logNorm + e * logCos);
}

// D(T⁻¹(h; Δ)) (eq. 5); p.z² = (1 - t)(1 + t) goes straight into L (no square root), the
// fastest of the forms compared in docs/benchmarks.md (libmdf evaluation).
template <class T>
T radialMdf(const Lobe<T>& lobe, const RadialPreimageCore<T>& pre) {
  const T w = (T(1) - pre.t) * (T(1) + pre.t);
  return expOrZero(logAnisoMdfFromW(lobe, pre.p.x, pre.p.y, w));
}

// D(M⁻¹(h; Δ))·(q.z/p.z)·|dM⁻¹/dq|² (MATH.md section 6), h.z >= 0, as log N + e·log p.z
// with e the exponent along p. Where w = p.z² >= 1/2, log p.z = u·L(1 - w) with u = |p|²
// (logZOverUFromW(), Kahan's consistent pair: the digits of a small u are in p, and
// where p and p.z disagree, as they do for an h a rounding error off the unit sphere at
// |Δ| → 1, the mixture stays between them); towards the rim log(p.z), where w could
// underflow for h at a grazing angle while D is not yet 0 (e < 1). One log.
template <class T>
T mobiusMdf(const Lobe<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  const MobiusPreimage<T> pre = inverseMobiusWarpWithJacobian(Vec2<T>(h.x, h.y), h.z, tilt);
  const T x2 = pre.p.x * pre.p.x, y2 = pre.p.y * pre.p.y, u = x2 + y2;
  // e tested, not the weight: the test makes the compiler divide before the log (it sank
  // the division past the call otherwise, onto the chain). NaN (0/0) at p = 0: D = N.
  const T e = (lobe.ex * x2 + lobe.ey * y2) / u;
  if (!(e > T(0))) return std::exp(lobe.logNorm) * pre.factor;
  const T w = pre.pz * pre.pz;
  const T logZ = w >= T(0.5) ? u * logZOverUFromW(w) : std::log(pre.pz);
  return expOrZero(lobe.logNorm + e * logZ) * pre.factor;
}

}  // namespace detail

// The MDF of variant `v` for the lobe, the tilt and a unit half vector h in the base
// tangent frame. 0 outside the variant's support: h.z < 0 for aniso, mdf, mdf-jacobian
// and mobius (functions on the base disk); h·ñ <= 0 for nmap, frame and gltf-aniso (lobes
// about ñ).
// Never NaN or Inf for finite inputs that respect the invariants of Lobe and Tilt, h
// unit to rounding (tests/mdf/robustness_test.cpp).
template <class T>
T deformedMdf(Variant v, const Lobe<T>& lobe, const Tilt<T>& tilt, Vec3<T> h) {
  switch (v) {
    case Variant::Aniso:
      return anisoMdf(lobe, h);
    case Variant::Nmap:
      return detail::nmapMdf(lobe, tilt, h);
    case Variant::Frame: {
      const Vec3<T> hl = ShadingFrame<T>::fromTilt(tilt).toLocal(h);
      return anisoMdf(lobe, hl);
    }
    case Variant::Mdf: {
      if (h.z < T(0)) return T(0);
      return detail::radialMdf(lobe, radialPreimage(Vec2<T>(h.x, h.y), tilt));
    }
    case Variant::MdfJacobian: {
      if (h.z < T(0)) return T(0);
      const RadialPreimageCore<T> pre = radialPreimage(Vec2<T>(h.x, h.y), tilt);
      return detail::radialMdf(lobe, pre) * radialJacobianFactor(pre, tilt);
    }
    case Variant::Mobius: {
      if (h.z < T(0)) return T(0);
      return detail::mobiusMdf(lobe, tilt, h);
    }
    case Variant::GltfAniso:
      return gltfAnisoMdf(GltfAnisotropy<T>::fromLobe(lobe), tilt, h);
  }
  return T(0);
}

// The same at the disk point q (h = the unit vector over q): what the LUT tabulates.
template <class T>
T deformedMdf(Variant v, const Lobe<T>& lobe, const Tilt<T>& tilt, Vec2<T> q) {
  return deformedMdf(v, lobe, tilt, diskToHemisphere(q));
}

}  // namespace mdf
