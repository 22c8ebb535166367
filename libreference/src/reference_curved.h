// The sphere and torus of the reference (reference.h, CurvedSurface): parametrisation,
// tangent frame, the inverse map from a point to (u, v), and the normal of the carved
// surface (MATH.md section 13). Private to libreference.
#pragma once

#include <array>

#include "reference/reference.h"

namespace render::detail {

// An orthonormal frame (t, b, n); toLocal gives a vector's components in it.
struct SurfaceFrame {
  Vec3d t{1, 0, 0}, b{0, 1, 0}, n{0, 0, 1};
  Vec3d toLocal(Vec3d a) const { return Vec3d(dot(a, t), dot(a, b), dot(a, n)); }
  Vec3d fromLocal(Vec3d a) const { return a.x * t + a.y * b + a.z * n; }

 private:
  static double dot(Vec3d a, Vec3d c) { return a.x * c.x + a.y * c.y + a.z * c.z; }
};

class CurvedGeometry {
 public:
  explicit CurvedGeometry(const CurvedSurface& s);

  // The point P(u, v) + d n(u, v).
  Vec3d position(double u, double v, double d) const;
  // The tangent frame of the smooth shape at (u, v).
  SurfaceFrame frame(double u, double v) const;
  // (u, v) of a point of the shape displaced along its normal (exact for any
  // displacement that keeps the point on its side of the centre or of the tube's circle).
  std::array<double, 2> parameters(Vec3d p) const;
  // The field's tile coordinates of (u, v), in [0, 1)².
  std::array<double, 2> tile(double u, double v) const;
  // The shading normal at (u, v) in the frame (t, b, n), unit: the carved surface's
  // normal when the field has a height, else the field's normal as it is (a normal map).
  Vec3d normal(double u, double v) const;
  // The displacement at (u, v), world units: tileLength · H (0 without a height).
  double displacement(double u, double v) const;
  // The closest hit of o + t d (t > 0) on the smooth shape near t0, or t0 where the
  // refinement does not converge close to it.
  double refine(Vec3d o, Vec3d d, double t0) const;
  // The largest distance between the smooth shape and its grid's flat cells.
  double sagitta() const;
  // The world extent of the shape (its bounding box's largest side).
  double extent() const;

  const CurvedSurface& surface() const { return *s_; }
  double uRange() const { return u_; }

 private:
  // |∂P/∂u|, |∂P/∂v| and the normal curvatures along t and b (n_σ = κ t, outward n).
  struct Metric {
    double pu, pv, kt, kb;
  };
  Metric metric(double u, double v) const;

  const CurvedSurface* s_;
  bool torus_;
  double u_;  // the u range: 1, or uRepeat for the torus
  double tileLength_;
};

}  // namespace render::detail
