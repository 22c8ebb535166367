// Pits and scratches carved into a flat, periodic tile: Kang 2010, section 2.4
// ("흠집 텍스처의 생성": a concave hemispherical pit, moved, resized, made shallower and
// stretched, wrapped at the tile's edges so that the texture tiles without a seam), in
// the form of MATH.md section 7.
//
// Units and conventions, everywhere in libscratch:
// - The tile is the unit square of texture space (u, v), u to the right, v up (OpenGL).
//   Lengths (centre, radius, height) are in tile units: a radius of 0.01 is 1% of the
//   tile's width and of its height (on a non-square image the texels are not square).
// - Angles are in radians, counter-clockwise from +u (the tangent t, the brushing
//   direction e_x of the MDF) towards +v.
// - Normals are tangent-space unit vectors (x along +u, y along +v, z out of the
//   surface), in the OpenGL convention; a DirectX map is the same with y negated, which
//   is the writer's business.
// - A slope is the LEAN slope (n.x / n.z, n.y / n.z) = -∇H.
//
// Pure math: no I/O, no CGAL (blue-noise relaxation is passed in, see generate.h).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace scratch {

// glm's double vectors: tile coordinates (x along u, y along v) and slopes.
using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;

// One pit (MATH.md section 7). Its footprint is the ellipse with semi-axes
// stretch·radius along `angle` and radius across; it carves
//     H(x) = -depth · radius · sqrt(1 - |q|²),   q = diag(1/(s r), 1/r) · Rot(-θ) · w,
// w = x - c - round(x - c), for |q| < 1.
struct Pit {
  Vec2 centre{};         // in [0, 1)²
  double radius = 0.01;  // r > 0, the semi-axis across
  double depth = 1;      // d in (0, 1]: the depth ratio, 1 is a hemisphere (depth d·r)
  double angle = 0;      // θ, radians: the direction of the long axis
  double stretch = 1;    // s >= 1: the long semi-axis is s·r (1: round, large: a scratch)
};

// Largest footprint the wrap keeps exactly periodic (MATH.md section 7): s·r < 0.5.
inline constexpr double kMaxFootprint = 0.5;

// Thrown for a pit that is not valid (not finite, r <= 0, d outside (0, 1], s < 1, or
// s·r >= 0.5); the message names the pit and the numbers.
struct InvalidPit : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Throws InvalidPit when `p` is not valid; `index` only names it in the message.
void validatePit(const Pit& p, size_t index);

// w = x - c - round(x - c), component-wise: the displacement to the nearest periodic
// copy of c.
Vec2 wrapDelta(Vec2 x, Vec2 c);

// A pit prepared for evaluation: the linear map from w to q and the gradient factors.
struct PitShape {
  Vec2 centre{};
  double radius, depth;
  double cosA, sinA;         // of the angle
  double invLong, invCross;  // 1/(s r), 1/r
  double stretch;
  Vec2 halfExtent{};  // of the footprint's axis-aligned bounding box, tile units

  explicit PitShape(const Pit& p);
  // q of a wrapped displacement w.
  Vec2 q(Vec2 w) const {
    return {(cosA * w.x + sinA * w.y) * invLong, (-sinA * w.x + cosA * w.y) * invCross};
  }
  // The footprint's area, π s r².
  double area() const;
};

// What the field holds at one point.
struct FieldSample {
  int64_t id = -1;       // the winning (deepest) pit, -1 where no pit carves
  double height = 0;     // H, tile units, <= 0
  Vec3 normal{0, 0, 1};  // unit, tangent space, OpenGL
  Vec2 slope{};          // -∇H, its length limited to maxSlope (see samplePit)
};

// The default limit of slope lengths: 100 is 89.4° from the macro normal. A hemisphere's
// rim has an infinite slope; LEAN moments need finite ones (and a half float's range).
inline constexpr double kDefaultMaxSlope = 100;

// The analytic sample of one pit at wrapped displacement w with |q| < 1 (the caller
// has tested that): height, normal = normalize(-∂H/∂u, -∂H/∂v, 1) written as
// normalize(-G, z) with z = sqrt(1 - |q|²) and G = d·r·Mᵀq, which stays finite and unit
// at the rim (z -> 0: the normal is horizontal, |Δ| -> 1). The slope is -G/z, limited
// to length maxSlope (it keeps its direction). `id` is left at -1.
FieldSample samplePit(const PitShape& pit, Vec2 w, double maxSlope = kDefaultMaxSlope);

// A set of pits on the periodic tile. Overlapping pits combine by the minimum
// (carving): the deepest pit wins (ties: the lower index) and gives the normal.
class PitField {
 public:
  // Validates every pit (InvalidPit).
  explicit PitField(std::vector<Pit> pits);

  const std::vector<Pit>& pits() const { return pits_; }
  const std::vector<PitShape>& shapes() const { return shapes_; }
  size_t size() const { return pits_.size(); }
  // The largest depth d·r of any pit (0 when empty): the scale of height maps.
  double maxDepth() const { return maxDepth_; }

  // The field at x (any real x: the field has period 1 in u and v). Brute force over
  // all pits, O(N): for tests and probes; rasterize() (raster.h) bins.
  FieldSample at(Vec2 x, double maxSlope = kDefaultMaxSlope) const;

 private:
  std::vector<Pit> pits_;
  std::vector<PitShape> shapes_;
  double maxDepth_ = 0;
};

}  // namespace scratch
