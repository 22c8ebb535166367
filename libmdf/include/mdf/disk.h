// The unit disk of half-vector directions (MATH.md section 1).
//
// A unit vector h of the upper hemisphere (tangent space: x = t, y = b, z = n) is
// identified with its disk point p = (h.x, h.y); dω = dp / h.z.
#pragma once

#include <cmath>

#include "mdf/vec.h"

namespace mdf {

// z of the unit vector over the disk point p, written sqrt((1 - r)(1 + r)) with r = |p|
// so that digits survive near the rim (1 - r² would cancel). Points outside the disk
// (r > 1 by rounding) give 0.
template <class T>
T diskZ(Vec2<T> p) {
  const T r = std::hypot(p.x, p.y);
  const T z2 = (T(1) - r) * (T(1) + r);
  return z2 > T(0) ? std::sqrt(z2) : T(0);
}

// The unit vector over the disk point p.
template <class T>
Vec3<T> diskToHemisphere(Vec2<T> p) {
  return Vec3<T>(p.x, p.y, diskZ(p));
}

// Shirley and Chiu's concentric square-to-disk map in pbrt's form: (a, b) in [-1, 1]²
// to the unit disk, area preserving up to the constant π/4. (0, 0) maps to (0, 0).
template <class T>
Vec2<T> concentric(T a, T b) {
  if (a == T(0) && b == T(0)) return Vec2<T>(0, 0);
  T r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = (kPi<T> / 4) * (b / a);
  } else {
    r = b;
    phi = kPi<T> / 2 - (kPi<T> / 4) * (a / b);
  }
  return Vec2<T>(r * std::cos(phi), r * std::sin(phi));
}

// Inverse of concentric(): a disk point back to (a, b) in [-1, 1]². Used to find the
// table cell of a point (lut.h), the way a shader addresses a LUT.
template <class T>
Vec2<T> inverseConcentric(Vec2<T> p) {
  const T r = std::hypot(p.x, p.y);
  if (r == T(0)) return Vec2<T>(0, 0);
  // Left/right wedges (|φ| <= π/4 about ±x) came from |a| > |b|: r = a.
  if (std::abs(p.x) >= std::abs(p.y)) {
    const T a = std::copysign(r, p.x);
    return Vec2<T>(a, a * (T(4) / kPi<T>)*std::atan(p.y / p.x));
  }
  const T b = std::copysign(r, p.y);
  return Vec2<T>(b * (T(4) / kPi<T>)*std::atan(p.x / p.y), b);
}

}  // namespace mdf
