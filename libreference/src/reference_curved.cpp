// The sphere and torus of the reference renderer (reference_curved.h): the preview's
// parametrisations (mesh.cpp, makeSphere and makeTorus) and the carved surface of MATH.md
// section 13.
#include "reference_curved.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace render {

namespace {

constexpr double kPi = mdf::kPi<double>;
// Cells per full turn at least: the flat cells stay within 1.9e-5 of the radius.
constexpr int64_t kMinCellsPerTurn = 512;

double wrap01(double x) {
  x -= std::floor(x);
  return x < 1 ? x : 0;  // -1e-17 wraps to 1 in floating point
}

double angle01(double y, double x) {
  return wrap01(std::atan2(y, x) / (2 * kPi));
}

}  // namespace

int CurvedSurface::cells() const {
  return cellsPerTile > 0 ? cellsPerTile : tessellationCells(field.smallestFeature);
}

std::array<int64_t, 2> CurvedSurface::grid() const {
  const bool torus = shape == Shape::Torus;
  const double c = cells(), range = torus ? uRepeat : 1;
  // 1e-9: a whole number of tiles (2 × 64 cells) is 128 cells, not 129.
  const int64_t nu =
      std::max<int64_t>(kMinCellsPerTurn, int64_t(std::ceil(c * tilingU * range - 1e-9)));
  const int64_t nv = std::max<int64_t>(torus ? kMinCellsPerTurn : kMinCellsPerTurn / 2,
                                       int64_t(std::ceil(c * tilingV - 1e-9)));
  return {nu, nv};
}

double CurvedSurface::tileLength() const {
  return (shape == Shape::Torus ? 2 * kPi * minorRadius : kPi * radius) / tilingV;
}

namespace detail {

CurvedGeometry::CurvedGeometry(const CurvedSurface& s)
    : s_(&s),
      torus_(s.shape == CurvedSurface::Shape::Torus),
      u_(torus_ ? s.uRepeat : 1),
      tileLength_(s.tileLength()) {}

Vec3d CurvedGeometry::position(double u, double v, double d) const {
  const SurfaceFrame f = frame(u, v);
  if (!torus_) return (s_->radius + d) * f.n;
  const double a = 2 * kPi * u / u_;
  const Vec3d ring(std::cos(a), 0, -std::sin(a));
  return s_->radius * ring + (s_->minorRadius + d) * f.n;
}

SurfaceFrame CurvedGeometry::frame(double u, double v) const {
  SurfaceFrame f;
  if (!torus_) {
    const double phi = 2 * kPi * u, theta = kPi * (1 - v);
    const double sp = std::sin(phi), cp = std::cos(phi);
    // Exact zeros at the poles (v = 0 or 1), so that a pole's vertices coincide.
    const double st = v <= 0 || v >= 1 ? 0 : std::sin(theta), ct = std::cos(theta);
    f.t = Vec3d(-sp, 0, -cp);
    f.b = Vec3d(-ct * cp, st, ct * sp);
    f.n = Vec3d(st * cp, ct, -st * sp);
    return f;
  }
  const double a = 2 * kPi * u / u_, beta = 2 * kPi * v;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(beta), sb = std::sin(beta);
  f.t = Vec3d(-sa, 0, -ca);
  f.b = Vec3d(-sb * ca, cb, sb * sa);
  f.n = Vec3d(cb * ca, sb, -cb * sa);
  return f;
}

std::array<double, 2> CurvedGeometry::parameters(Vec3d p) const {
  if (!torus_) {
    const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    const double theta = std::acos(std::clamp(r > 0 ? p.y / r : 1.0, -1.0, 1.0));
    return {angle01(-p.z, p.x), 1 - theta / kPi};
  }
  const double u = angle01(-p.z, p.x);
  const double a = 2 * kPi * u;
  const double radial =
      p.x * std::cos(a) - p.z * std::sin(a);  // along the ring's outward direction
  return {u * u_, angle01(p.y, radial - s_->radius)};
}

std::array<double, 2> CurvedGeometry::tile(double u, double v) const {
  return {wrap01(s_->tilingU * u), wrap01(s_->tilingV * v)};
}

CurvedGeometry::Metric CurvedGeometry::metric(double /*u*/, double v) const {
  if (!torus_) {
    const double st = std::sin(kPi * (1 - v)), r = s_->radius;
    return {2 * kPi * r * st, kPi * r, 1 / r, 1 / r};
  }
  const double cb = std::cos(2 * kPi * v), ring = s_->radius + s_->minorRadius * cb;
  return {2 * kPi * ring / u_, 2 * kPi * s_->minorRadius, cb / ring, 1 / s_->minorRadius};
}

double CurvedGeometry::displacement(double u, double v) const {
  if (!s_->field.height) return 0;
  const auto [s, w] = tile(u, v);
  return tileLength_ * s_->field.height(s, w);
}

Vec3d CurvedGeometry::normal(double u, double v) const {
  const auto [s, w] = tile(u, v);
  Vec3d nf = s_->field.normal ? s_->field.normal(s, w) : Vec3d(0, 0, 1);
  if (!s_->field.height) return nf;
  // MATH.md section 13: (λ ñ.x / (1 + κ_t d), ñ.y / (1 + κ_b d), ñ.z), normalised; the
  // stretch λ of the tile along t grows without bound at the sphere's poles.
  const Metric m = metric(u, v);
  const double d = tileLength_ * s_->field.height(s, w);
  const double lambda = tileLength_ * s_->tilingU / std::max(m.pu, 1e-12 * tileLength_);
  const Vec3d n(lambda * nf.x / (1 + m.kt * d), nf.y / (1 + m.kb * d), nf.z);
  const double len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  return len > 0 ? n / len : Vec3d(0, 0, 1);
}

double CurvedGeometry::refine(Vec3d o, Vec3d d, double t0) const {
  if (!torus_) {
    // |o + t d|² = R²: the root nearest t0, in the cancellation-free form.
    const double a = glm::dot(d, d), b = glm::dot(o, d),
                 c = glm::dot(o, o) - s_->radius * s_->radius;
    const double disc = b * b - a * c;
    if (!(disc >= 0) || !(a > 0)) return t0;
    const double q = -(b + std::copysign(std::sqrt(disc), b));
    const double t1 = q / a, t2 = q != 0 ? c / q : t1;
    return std::abs(t1 - t0) < std::abs(t2 - t0) ? t1 : t2;
  }
  // Newton on f(p) = (|p_xz| - R)² + y² - r² along the ray, from the grid's hit.
  const double R = s_->radius, r = s_->minorRadius;
  double t = t0;
  for (int k = 0; k < 6; ++k) {
    const Vec3d p = o + t * d;
    const double rho = std::hypot(p.x, p.z);
    if (!(rho > 0)) return t0;
    const double f = (rho - R) * (rho - R) + p.y * p.y - r * r;
    const Vec3d grad(2 * (rho - R) * p.x / rho, 2 * p.y, 2 * (rho - R) * p.z / rho);
    const double df = glm::dot(grad, d);
    if (!(std::abs(df) > 0)) return t0;
    const double step = f / df;
    t -= step;
    if (std::abs(step) <= 1e-12 * (std::abs(t) + 1)) break;
  }
  // A grid hit is within a cell's sagitta of the shape: further is another root.
  const double tolerance = 8 * sagitta() / std::max(glm::length(d), 1e-300) + 1e-9;
  return std::abs(t - t0) <= tolerance * (1 + std::abs(t0)) ? t : t0;
}

double CurvedGeometry::sagitta() const {
  const auto [nu, nv] = s_->grid();
  if (!torus_)
    return s_->radius *
           std::max(1 - std::cos(kPi / double(nu)), 1 - std::cos(0.5 * kPi / double(nv)));
  return std::max((s_->radius + s_->minorRadius) * (1 - std::cos(kPi / double(nu))),
                  s_->minorRadius * (1 - std::cos(kPi / double(nv))));
}

double CurvedGeometry::extent() const {
  return 2 * (torus_ ? s_->radius + s_->minorRadius : s_->radius);
}

}  // namespace detail

std::unique_ptr<RayScene> buildCurvedScene(const CurvedSurface& s) {
  auto finitePositive = [](double x) { return x > 0 && std::isfinite(x); };
  if (!finitePositive(s.radius))
    throw std::invalid_argument("surface: radius must be finite and > 0");
  const bool torus = s.shape == CurvedSurface::Shape::Torus;
  if (torus && (!finitePositive(s.minorRadius) || !(s.minorRadius < s.radius)))
    throw std::invalid_argument("surface: the torus needs 0 < minor radius < radius");
  if (torus && (s.uRepeat < 1 || s.uRepeat > 1024))
    throw std::invalid_argument("surface: uRepeat must be 1 to 1024");
  if (!finitePositive(s.tilingU) || !finitePositive(s.tilingV) || s.tilingU > 1e4 ||
      s.tilingV > 1e4)
    throw std::invalid_argument("surface: tiling must be in (0, 1e4]");
  const int cells = s.cells();
  const auto [nu, nv] = s.grid();
  if (nu + 1 > (1 << 20) || nv + 1 > (1 << 20))
    throw std::invalid_argument("surface: " + std::to_string(cells) + " cells per tile give " +
                                std::to_string(nu + 1) + " x " + std::to_string(nv + 1) +
                                " vertices; at most 2^20 a side");
  const detail::CurvedGeometry geometry(s);
  // Carving keeps a point on its side of the centre (sphere) or of the tube's circle
  // (torus), where the inverse map (parameters) holds.
  const double limit = torus ? s.minorRadius : s.radius;
  VertexGrid grid;
  grid.verticesX = int(nu + 1);
  grid.verticesY = int(nv + 1);
  std::atomic<bool> tooDeep{false};
  grid.position = [&](int i, int j) {
    // The seams repeat their first row or column exactly (no crack): u wraps, and so does
    // v on the torus; the sphere's poles are single points.
    const double u = geometry.uRange() * double(i % nu) / double(nu);
    const double v = torus ? double(j % nv) / double(nv) : double(j) / double(nv);
    const double d = geometry.displacement(u, v);
    if (!(d > -0.999 * limit)) tooDeep = true;
    const Vec3d p = geometry.position(u, v, d);
    return std::array<float, 3>{float(p.x), float(p.y), float(p.z)};
  };
  auto rays = RayScene::fromVertexGrid(grid);
  if (tooDeep)
    throw std::invalid_argument(std::string("surface: pits deeper than the ") +
                                (torus ? "tube's" : "sphere's") +
                                " radius (lower the depth or raise the tiling)");
  return rays;
}

}  // namespace render
