// The filtered techniques (MATH.md section 16): a pixel's footprint of the normal map as
// its mean slope and slope covariance (LEAN moments), and each technique's lobe widened
// by that covariance in the lobe's own domain. What preview.frag does under MDF_FILTERED.
//
// Conventions: the material frame of variants.h (x along e_x); slopes s = (n.x, n.y) / n.z.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

#include "mdf/brdf.h"
#include "mdf/variants.h"

namespace mdf {

// How a technique reads the normal map: one normal a pixel, or the footprint's moments.
enum class Filter { None, Moments };

constexpr std::string_view filterName(Filter f) {
  return f == Filter::Moments ? "moments" : "none";
}

constexpr std::optional<Filter> parseFilter(std::string_view name) {
  if (name == "none") return Filter::None;
  if (name == "moments") return Filter::Moments;
  return std::nullopt;
}

// The variants with a filtered form: every one that reads the normal map (aniso does not).
constexpr bool hasFilteredForm(Variant v) {
  return v != Variant::Aniso;
}

// A symmetric 2×2 covariance of slopes (or any symmetric 2×2 matrix).
template <class T>
struct SlopeCov {
  T xx = T(0), yy = T(0), xy = T(0);
  bool zero() const { return xx == T(0) && yy == T(0) && xy == T(0); }
};

// The footprint: the unit normal of its mean slope, and its covariance.
template <class T>
struct Footprint {
  Vec3<T> normal{T(0), T(0), T(1)};
  SlopeCov<T> cov;
};

// From LEAN moments (E[sx], E[sy], E[sx²], E[sy²], E[sx sy]): ñ = normalize(E[s], 1),
// C = E[s sᵀ] - E[s] E[s]ᵀ with its diagonal kept >= 0 and |C.xy| <= sqrt(C.xx C.yy)
// (the rounding of the moments may leave it just outside the positive cone).
template <class T>
Footprint<T> footprintFromMoments(T sx, T sy, T sxx, T syy, T sxy) {
  Footprint<T> f;
  f.normal = glm::normalize(Vec3<T>(sx, sy, T(1)));
  f.cov.xx = std::max(sxx - sx * sx, T(0));
  f.cov.yy = std::max(syy - sy * sy, T(0));
  const T lim = std::sqrt(f.cov.xx * f.cov.yy);
  f.cov.xy = std::clamp(sxy - sx * sy, -lim, lim);
  return f;
}

// G C Gᵀ for the 2×2 G = [g00 g01; g10 g11].
template <class T>
SlopeCov<T> congruence(T g00, T g01, T g10, T g11, const SlopeCov<T>& c) {
  const T a0 = g00 * c.xx + g01 * c.xy, a1 = g00 * c.xy + g01 * c.yy;
  const T b0 = g10 * c.xx + g11 * c.xy, b1 = g10 * c.xy + g11 * c.yy;
  return {a0 * g00 + a1 * g01, b0 * g10 + b1 * g11, a0 * g10 + a1 * g11};
}

// The footprint's covariance in the domain of variant v's lobe about the tilt (MATH.md
// section 16, "The rule"): G C Gᵀ with G = ñ.z [t'; b'] (frame, nmap), ñ.z (I - Δ Δᵀ)
// (mdf, mdf-jacobian), (I - Δ Δᵀ) / ñ.z (mobius), I (gltf-aniso, aniso).
template <class T>
SlopeCov<T> covarianceInLobeDomain(Variant v, const Tilt<T>& tilt, const SlopeCov<T>& c) {
  const Vec2<T> d = tilt.delta;
  switch (v) {
    case Variant::Nmap:
    case Variant::Frame: {
      const ShadingFrame<T> f = ShadingFrame<T>::fromTilt(tilt);
      return congruence(tilt.nz * f.t.x, tilt.nz * f.t.y, tilt.nz * f.b.x, tilt.nz * f.b.y, c);
    }
    case Variant::Mdf:
    case Variant::MdfJacobian:
    case Variant::Mobius: {
      const T k = v == Variant::Mobius ? T(1) / tilt.nz : tilt.nz;
      return congruence(k * (T(1) - d.x * d.x), -k * d.x * d.y, -k * d.x * d.y,
                        k * (T(1) - d.y * d.y), c);
    }
    default:
      return c;
  }
}

// The principal axes of a symmetric 2×2 matrix in the eigenframe nearest to x (MATH.md
// 10.3): `along` the eigenvalue of the axis at `rotation` in [-π/4, π/4], `across` the
// other's.
template <class T>
struct PrincipalAxes {
  T along = T(0), across = T(0), rotation = T(0);
};

template <class T>
PrincipalAxes<T> principalAxes(const SlopeCov<T>& m) {
  const T mean = T(0.5) * (m.xx + m.yy), half = T(0.5) * (m.xx - m.yy);
  const T r = std::hypot(half, m.xy);
  const T hi = mean + r;
  const T det = m.xx * m.yy - m.xy * m.xy;
  const T lo = hi > T(0) ? std::max(det / hi, T(0)) : T(0);  // no cancellation in mean - r
  const T theta = T(0.5) * std::atan2(T(2) * m.xy, m.xx - m.yy);
  if (std::abs(theta) <= kPi<T> / T(4)) return {hi, lo, theta};
  return {lo, hi, theta > T(0) ? theta - kPi<T> / T(2) : theta + kPi<T> / T(2)};
}

// Slope variance 1 / (e - 1) of an AS exponent (MATH.md 10.1), exponents below
// kGgxMinExponent (1.0001) read as it, and its inverse.
template <class T>
T lobeSlopeVariance(T e) {
  return T(1) / (std::max(e, kGgxMinExponent<T>) - T(1));
}
template <class T>
T lobeExponentFromVariance(T var) {
  return T(1) + T(1) / std::min(var, T(1) / (kGgxMinExponent<T> - T(1)));
}

// The lobe of a technique widened by a covariance already in its domain: exponents and
// the turn ψ of its frame about z (MATH.md section 16). A zero covariance gives the base
// lobe itself.
template <class T>
struct WidenedLobe {
  Lobe<T> lobe;
  T rotation = T(0);
};

template <class T>
WidenedLobe<T> widenedLobe(const Lobe<T>& base, const SlopeCov<T>& inDomain) {
  if (inDomain.zero()) return {base, T(0)};
  const T vx = lobeSlopeVariance(base.ex), vy = lobeSlopeVariance(base.ey);
  const PrincipalAxes<T> a =
      principalAxes(SlopeCov<T>{vx + inDomain.xx, vy + inDomain.yy, inDomain.xy});
  // Σ' >= Σ: no variance below the base's least, which the rounding of a nearly singular
  // G C Gᵀ (mobius at |Δ| -> 1) can give.
  const T least = std::min(vx, vy);
  return {Lobe<T>(lobeExponentFromVariance(std::max(a.along, least)),
                  lobeExponentFromVariance(std::max(a.across, least))),
          a.rotation};
}

// gltf-aniso widened in the geometric plane by Beckmann's variance α²/2 per axis (MATH.md
// section 16): A = R diag(α_t², α_b²) Rᵀ + 2 C, α the square roots of its eigenvalues
// (clamped to 1), the direction the larger's axis.
template <class T>
GltfAnisotropy<T> widenedGltf(const GltfAnisotropy<T>& g, const SlopeCov<T>& c) {
  if (c.zero()) return g;
  const T at2 = sqr(g.alphaT()), ab2 = sqr(g.alphaB());
  const T len = std::hypot(g.direction.x, g.direction.y);
  const Vec2<T> d = len > T(0) ? g.direction / len : Vec2<T>(T(1), T(0));
  const SlopeCov<T> a{at2 * d.x * d.x + ab2 * d.y * d.y + T(2) * c.xx,
                      at2 * d.y * d.y + ab2 * d.x * d.x + T(2) * c.yy,
                      (at2 - ab2) * d.x * d.y + T(2) * c.xy};
  const PrincipalAxes<T> p = principalAxes(a);
  const T hiA = std::min(std::sqrt(std::max(p.along, p.across)), T(1));
  const T loA = std::min(std::sqrt(std::min(p.along, p.across)), T(1));
  const T psi = p.along >= p.across ? p.rotation : p.rotation + kPi<T> / T(2);
  GltfAnisotropy<T> out;
  out.alphaRoughness = loA;
  out.strength = loA < T(1) ? std::sqrt(std::clamp((hiA - loA) / (T(1) - loA), T(0), T(1))) : T(0);
  out.direction = Vec2<T>(std::cos(psi), std::sin(psi));
  return out;
}

// v in the frame turned by ψ about z: (c x + s y, -s x + c y, z).
template <class T>
Vec3<T> turnedAboutZ(Vec3<T> v, T cosPsi, T sinPsi) {
  return Vec3<T>(cosPsi * v.x + sinPsi * v.y, -sinPsi * v.x + cosPsi * v.y, v.z);
}

// f_s of the filtered technique (mdf::specularBrdf with the widened lobe): ñ the footprint's
// normal, C its covariance in the material frame's macro slopes, l and v as specularBrdf's.
// A variant without a filtered form, or C = 0, gives specularBrdf itself.
template <class T>
Vec3<T> filteredSpecularBrdf(const Material<T>& m, Vec3<T> n, const SlopeCov<T>& c, Vec3<T> l,
                             Vec3<T> v) {
  const Tilt<T> tilt = Tilt<T>::fromNormal(n);
  if (!hasFilteredForm(m.variant) || c.zero()) return specularBrdf(m, tilt, l, v);
  if (m.variant == Variant::GltfAniso)
    return gltfAnisoBrdf(widenedGltf(GltfAnisotropy<T>::fromLobe(m.lobe), c), m.f0, tilt, l, v);
  const WidenedLobe<T> w = widenedLobe(m.lobe, covarianceInLobeDomain(m.variant, tilt, c));
  const T cp = std::cos(w.rotation), sp = std::sin(w.rotation);
  Material<T> mw = m;
  mw.lobe = w.lobe;
  return specularBrdf(mw, Tilt<T>::fromNormal(turnedAboutZ(n, cp, sp)), turnedAboutZ(l, cp, sp),
                      turnedAboutZ(v, cp, sp));
}

// The MDF of the filtered technique at h (the furnace and the stability tests): D of the
// widened lobe in the turned frame (gltf-aniso: the widened material's D).
template <class T>
T filteredMdf(Variant v, const Lobe<T>& base, Vec3<T> n, const SlopeCov<T>& c, Vec3<T> h) {
  const Tilt<T> tilt = Tilt<T>::fromNormal(n);
  if (!hasFilteredForm(v) || c.zero()) return deformedMdf(v, base, tilt, h);
  if (v == Variant::GltfAniso)
    return gltfAnisoMdf(widenedGltf(GltfAnisotropy<T>::fromLobe(base), c), tilt, h);
  const WidenedLobe<T> w = widenedLobe(base, covarianceInLobeDomain(v, tilt, c));
  const T cp = std::cos(w.rotation), sp = std::sin(w.rotation);
  return deformedMdf(v, w.lobe, Tilt<T>::fromNormal(turnedAboutZ(n, cp, sp)),
                     turnedAboutZ(h, cp, sp));
}

}  // namespace mdf
