// What the reference tests check the renderer against, written independently of it:
// Ashikhmin–Shirley by hand (MATH.md section 2), so that they do not lean on
// mdf::specularBrdf, which the renderer calls; and the normal quantile of their z-tests.
#pragma once

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "reference/reference.h"

namespace reference_test {

// f_s in a local frame whose z is the (macro or carved) normal.
inline render::Vec3d handAshikhminShirley(double ex, double ey, render::Vec3d f0, render::Vec3d l,
                                          render::Vec3d v) {
  using render::Vec3d;
  if (l.z <= 0 || v.z <= 0) return Vec3d(0);
  const Vec3d h = glm::normalize(l + v);
  const double u = h.x * h.x + h.y * h.y;
  const double e = u > 0 ? (ex * h.x * h.x + ey * h.y * h.y) / u : 0.5 * (ex + ey);
  const double D = std::sqrt((ex + 1) * (ey + 1)) / (2 * std::numbers::pi) * std::pow(h.z, e);
  const double hl = glm::dot(h, l);
  const Vec3d F = f0 + (Vec3d(1) - f0) * std::pow(1 - hl, 5.0);
  return F * (D / (4 * hl * std::max(l.z, v.z)));
}

// The two-sided normal quantile: z with P(|Z| > z) = p.
inline double twoSidedZ(double p) {
  double lo = 0, hi = 40;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::numbers::sqrt2) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace reference_test
