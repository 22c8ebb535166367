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

// The two Phong-like exponents of the lobe: e_x along the tangent t (the brushing
// direction), e_y along the bitangent b. Both finite and >= 0.
template <class T>
struct Lobe {
  T ex = T(0);
  T ey = T(0);
};

// log of the normalisation sqrt((e_x + 1)(e_y + 1)) / (2π).
template <class T>
T logNormalization(Lobe<T> lobe) {
  return T(0.5) * (std::log1p(lobe.ex) + std::log1p(lobe.ey)) - std::log(T(2) * kPi<T>);
}

// L(u) = log(z) / u for the disk point with u = x² + y² and z = sqrt(1 - u) (z given by
// the caller, who often knows it to more digits than 1 - u does). MATH.md section 2:
// 0.5·log1p(-u)/u where u is small or moderate (no pole: L(0) = -1/2), log(z)/u towards
// the rim where z carries the digits.
template <class T>
T logZOverU(T u, T z) {
  if (u == T(0)) return T(-0.5);
  if (u < T(0.5)) return T(0.5) * std::log1p(-u) / u;
  return std::log(z) / u;
}

// log D at the disk point (x, y) whose unit vector has height z (z = h.z >= 0).
// Returns -inf where D is 0 (the horizon with a positive exponent).
template <class T>
T logAnisoMdf(Lobe<T> lobe, T x, T y, T z) {
  const T weight = lobe.ex * x * x + lobe.ey * y * y;  // (e_x cos²φ + e_y sin²φ)·u
  if (weight == T(0)) return logNormalization(lobe);   // exponent 0: h.z^0 = 1, even at z = 0
  if (z <= T(0)) return -INFINITY;
  const T u = x * x + y * y;
  return logNormalization(lobe) + weight * logZOverU(u, z);
}

// D(h) for a unit vector h of the upper hemisphere; 0 below the horizon.
template <class T>
T anisoMdf(Lobe<T> lobe, Vec3<T> h) {
  if (h.z < T(0)) return T(0);
  return std::exp(logAnisoMdf(lobe, h.x, h.y, h.z));
}

// D at the disk point p (the unit vector over p).
template <class T>
T anisoMdf(Lobe<T> lobe, Vec2<T> p) {
  return std::exp(logAnisoMdf(lobe, p.x, p.y, diskZ(p)));
}

}  // namespace mdf
