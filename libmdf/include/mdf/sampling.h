// Exact sampling of the MDF densities.
//
// Ashikhmin–Shirley half-vector sampling (Ashikhmin & Shirley 2000, eq. 9 and 10):
//   φ = atan(sqrt((e_x + 1)/(e_y + 1)) · tan(π ξ1 / 2))  (first quadrant, mirrored to four)
//   cos θ = (1 - ξ2)^(1 / (e_x cos²φ + e_y sin²φ + 1))
// whose pdf over solid angle is D(h). The push-forward variants (mdf-jacobian, mobius)
// are sampled exactly by mapping the sample's disk point through the warp (MATH.md
// sections 5 and 6); `frame` by rotating the sample into (t', b', ñ).
#pragma once

#include <cmath>
#include <optional>

#include "mdf/variants.h"

namespace mdf {

template <class T>
struct HalfVectorSample {
  Vec3<T> h;  // unit, base tangent frame
  T pdf;      // over solid angle of h: equals deformedMdf(variant, ..., h)
};

// A half vector drawn from D for the uniform numbers u in [0, 1)².
template <class T>
Vec3<T> sampleAnisoMdf(Lobe<T> lobe, Vec2<T> u) {
  const T ratio = std::sqrt((lobe.ex + T(1)) / (lobe.ey + T(1)));
  const T x4 = T(4) * u.x;
  const int quadrant = std::min(3, static_cast<int>(x4));
  const T f = x4 - T(quadrant);
  auto firstQuadrant = [&](T s) { return std::atan(ratio * std::tan(kPi<T> / 2 * s)); };
  T phi;
  switch (quadrant) {
    case 0:
      phi = firstQuadrant(f);
      break;
    case 1:
      phi = kPi<T> - firstQuadrant(T(1) - f);
      break;
    case 2:
      phi = kPi<T> + firstQuadrant(f);
      break;
    default:
      phi = T(2) * kPi<T> - firstQuadrant(T(1) - f);
      break;
  }
  const T cp = std::cos(phi), sp = std::sin(phi);
  const T e = lobe.ex * cp * cp + lobe.ey * sp * sp;
  // cos θ = exp(log1p(-ξ2)/(e + 1)); 1 - cos θ via expm1 keeps sin θ accurate for large e.
  const T lg = std::log1p(-u.y) / (e + T(1));
  const T cosTheta = std::exp(lg);
  const T oneMinusCos = -std::expm1(lg);
  const T sinTheta = std::sqrt(std::max(T(0), oneMinusCos * (T(1) + cosTheta)));
  return Vec3<T>(sinTheta * cp, sinTheta * sp, cosTheta);
}

// An exact sample of variant v, or nullopt for the variants that are not densities
// (nmap, mdf, gltf-aniso: see isDensity()).
template <class T>
std::optional<HalfVectorSample<T>> sampleMdf(Variant v, Lobe<T> lobe, const Tilt<T>& tilt,
                                             Vec2<T> u) {
  const Vec3<T> h0 = sampleAnisoMdf(lobe, u);
  Vec3<T> h;
  switch (v) {
    case Variant::Aniso:
      h = h0;
      break;
    case Variant::Frame:
      h = glm::normalize(ShadingFrame<T>::fromTilt(tilt).toBase(h0));
      break;
    case Variant::MdfJacobian:
      h = diskToHemisphere(radialWarp(Vec2<T>(h0.x, h0.y), tilt));
      break;
    case Variant::Mobius:
      h = diskToHemisphere(mobiusWarp(Vec2<T>(h0.x, h0.y), tilt));
      break;
    case Variant::Nmap:
    case Variant::Mdf:
    case Variant::GltfAniso:
      return std::nullopt;
  }
  return HalfVectorSample<T>{h, deformedMdf(v, lobe, tilt, h)};
}

}  // namespace mdf
