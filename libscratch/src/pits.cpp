// Kang 2010, section 2.4; MATH.md section 7: the pit field and its analytic normal.
#include "scratch/pits.h"
#include "message_number.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace scratch {

using detail::num;

void validatePit(const Pit& p, size_t index) {
  const std::string who = "pit " + std::to_string(index) + ": ";
  if (!std::isfinite(p.centre.x) || !std::isfinite(p.centre.y) || !std::isfinite(p.radius) ||
      !std::isfinite(p.depth) || !std::isfinite(p.angle) || !std::isfinite(p.stretch))
    throw InvalidPit(who + "a parameter is not finite");
  if (!(p.radius > 0)) throw InvalidPit(who + "radius " + num(p.radius) + " must be > 0");
  if (!(p.depth > 0 && p.depth <= 1))
    throw InvalidPit(who + "depth ratio " + num(p.depth) + " must be in (0, 1]");
  if (!(p.stretch >= 1)) throw InvalidPit(who + "stretch " + num(p.stretch) + " must be >= 1");
  if (!(p.stretch * p.radius < kMaxFootprint))
    throw InvalidPit(who + "a pit must fit in half a tile (radius * stretch = " + num(p.radius) +
                     " * " + num(p.stretch) + " = " + num(p.radius * p.stretch) +
                     "; must be < 0.5)");
}

Vec2 wrapDelta(Vec2 x, Vec2 c) {
  const double dx = x.x - c.x, dy = x.y - c.y;
  return {dx - std::round(dx), dy - std::round(dy)};
}

PitShape::PitShape(const Pit& p)
    : centre(p.centre),
      radius(p.radius),
      depth(p.depth),
      cosA(std::cos(p.angle)),
      sinA(std::sin(p.angle)),
      invLong(1 / (p.stretch * p.radius)),
      invCross(1 / p.radius),
      stretch(p.stretch) {
  // Bounding box of the ellipse with semi-axes a = s r along (cos, sin), b = r across.
  const double a = p.stretch * p.radius, b = p.radius;
  halfExtent = {std::hypot(a * cosA, b * sinA), std::hypot(a * sinA, b * cosA)};
}

double PitShape::area() const {
  return std::numbers::pi * stretch * radius * radius;
}

FieldSample samplePit(const PitShape& pit, Vec2 w, double maxSlope) {
  const Vec2 q = pit.q(w);
  // 1 - |q|² as (1 - |q|)(1 + |q|) keeps digits at the rim (MATH.md section 1).
  const double len = std::hypot(q.x, q.y);
  const double z = std::sqrt(std::max(0.0, (1 - len) * (1 + len)));
  // G = d·r·Mᵀq, the gradient of H times z (finite at the rim).
  const double gx = pit.depth * (pit.cosA * q.x / pit.stretch - pit.sinA * q.y);
  const double gy = pit.depth * (pit.sinA * q.x / pit.stretch + pit.cosA * q.y);
  FieldSample s;
  s.height = -pit.depth * pit.radius * z;
  // Scale by the largest component first: no underflow for a tiny depth ratio.
  const double m = std::max({std::abs(gx), std::abs(gy), z});
  if (m > 0) {
    const double nx = -gx / m, ny = -gy / m, nz = z / m;
    const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
    s.normal = {nx / n, ny / n, nz / n};
  }
  const double g = std::hypot(gx, gy);
  if (g > maxSlope * z)
    s.slope = {-gx * (maxSlope / g), -gy * (maxSlope / g)};
  else if (z > 0)
    s.slope = {-gx / z, -gy / z};
  return s;
}

PitField::PitField(std::vector<Pit> pits) : pits_(std::move(pits)) {
  shapes_.reserve(pits_.size());
  for (size_t i = 0; i < pits_.size(); ++i) {
    validatePit(pits_[i], i);
    shapes_.emplace_back(pits_[i]);
    maxDepth_ = std::max(maxDepth_, pits_[i].depth * pits_[i].radius);
  }
}

FieldSample PitField::at(Vec2 x, double maxSlope) const {
  FieldSample best;
  for (size_t i = 0; i < shapes_.size(); ++i) {
    const PitShape& p = shapes_[i];
    const Vec2 w = wrapDelta(x, p.centre);
    if (std::abs(w.x) >= p.halfExtent.x || std::abs(w.y) >= p.halfExtent.y) continue;
    const Vec2 q = p.q(w);
    if (q.x * q.x + q.y * q.y >= 1) continue;
    FieldSample s = samplePit(p, w, maxSlope);
    if (best.id < 0 || s.height < best.height) {
      s.id = int64_t(i);
      best = s;
    }
  }
  return best;
}

}  // namespace scratch
