// The AS lobe widened by LEAN slope covariance (Olano and Baker 2010) and its glTF form:
// MATH.md section 10.
#include "scratch/roughness.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace scratch {

namespace {

// Slope variances are kept in [kMinVariance, kMaxVariance]: the top is the variance of
// kMinLobeExponent, the bottom an exponent of 1e12 (a zero variance would be an infinite one).
constexpr double kMaxVariance = 1 / (kMinLobeExponent - 1);
constexpr double kMinVariance = 1e-12;

// The eigen-decomposition of a symmetric 2×2 matrix: λ+ >= λ- and the angle of λ+'s axis
// in (-π/2, π/2].
struct Eigen2 {
  double hi, lo, angleHi;
};

Eigen2 eigen(const SlopeCovariance& c) {
  const double m = 0.5 * (c.xx + c.yy), d = 0.5 * (c.xx - c.yy);
  const double r = std::hypot(d, c.xy);
  return {m + r, m - r, 0.5 * std::atan2(2 * c.xy, c.xx - c.yy)};
}

}  // namespace

double asSlopeVariance(double exponent) {
  return 1 / (std::max(exponent, kMinLobeExponent) - 1);
}

double asExponentFromVariance(double variance) {
  return 1 + 1 / std::clamp(variance, kMinVariance, kMaxVariance);
}

double ggxAlphaFromAsExponent(double exponent) {
  return std::sqrt(2 * asSlopeVariance(exponent));
}

double asExponentFromGgxAlpha(double alpha) {
  return asExponentFromVariance(0.5 * alpha * alpha);
}

SlopeCovariance lobeCovariance(const AsLobe& lobe) {
  const double vx = asSlopeVariance(lobe.ex), vy = asSlopeVariance(lobe.ey);
  const double c = std::cos(lobe.rotation), s = std::sin(lobe.rotation);
  return {vx * c * c + vy * s * s, vx * s * s + vy * c * c, (vx - vy) * c * s};
}

AsLobe lobeFromCovariance(const SlopeCovariance& c) {
  const Eigen2 e = eigen(c);
  // The eigenframe nearest to (t, b): λ+'s axis when xx >= yy, else λ-'s (section 10.3).
  if (c.xx >= c.yy) return {asExponentFromVariance(e.hi), asExponentFromVariance(e.lo), e.angleHi};
  const double angleLo =
      e.angleHi > 0 ? e.angleHi - std::numbers::pi / 2 : e.angleHi + std::numbers::pi / 2;
  return {asExponentFromVariance(e.lo), asExponentFromVariance(e.hi), angleLo};
}

NormalFrameJacobian normalFrameJacobian(const Vec3& n) {
  // t' = normalize(t - n n.x) with t = (1, 0, 0); at the pole of t (n = ±t, not a
  // normal a height field has) the frame is taken as (b, n × b).
  const double k = 1 - n.x * n.x;
  double tx = 0, ty = 1, bx = -1, by = 0;
  if (k > 1e-24) {
    const double inv = 1 / std::sqrt(k);
    tx = k * inv;
    ty = -n.x * n.y * inv;
    const double tz = -n.x * n.z * inv;
    bx = n.y * tz - n.z * ty;  // b' = n × t'
    by = n.z * tx - n.x * tz;
  }
  return {n.z * tx, n.z * ty, n.z * bx, n.z * by};
}

SlopeCovariance covarianceInNormalFrame(const SlopeCovariance& c, const Vec3& n) {
  const NormalFrameJacobian j = normalFrameJacobian(n);
  const double j11 = j.j11, j12 = j.j12, j21 = j.j21, j22 = j.j22;
  // J C Jᵀ.
  const double a11 = j11 * c.xx + j12 * c.xy, a12 = j11 * c.xy + j12 * c.yy;
  const double a21 = j21 * c.xx + j22 * c.xy, a22 = j21 * c.xy + j22 * c.yy;
  return {a11 * j11 + a12 * j12, a21 * j21 + a22 * j22, a11 * j21 + a12 * j22};
}

AsLobe widenedLobe(const AsLobe& base, const SlopeCovariance& texel) {
  const SlopeCovariance b = lobeCovariance(base);
  return lobeFromCovariance({b.xx + texel.xx, b.yy + texel.yy, b.xy + texel.xy});
}

GltfLobe gltfLobe(const AsLobe& lobe) {
  const Eigen2 e = eigen(lobeCovariance(lobe));
  const double aHi = std::min(std::sqrt(2 * std::max(e.hi, 0.0)), 1.0);
  const double aLo = std::min(std::sqrt(2 * std::max(e.lo, 0.0)), 1.0);
  GltfLobe g;
  g.roughness = std::sqrt(aLo);
  // α along the direction = mix(α, 1, strength²) (KHR_materials_anisotropy).
  g.anisotropyStrength = aLo < 1 ? std::sqrt(std::clamp((aHi - aLo) / (1 - aLo), 0.0, 1.0)) : 0;
  g.direction = e.angleHi;
  return g;
}

SlopeCovariance momentCovariance(const float* m) {
  const double mx = m[0], my = m[1];
  return {std::max(double(m[2]) - mx * mx, 0.0), std::max(double(m[3]) - my * my, 0.0),
          double(m[4]) - mx * my};
}

namespace {

void checkRasterSizes(const RasterMaps& maps) {
  const size_t texels = size_t(maps.width) * size_t(maps.rows);
  if (maps.width < 1 || maps.rows < 1 || maps.normal.size() != 3 * texels ||
      (!maps.moments.empty() && maps.moments.size() != 5 * texels))
    throw std::invalid_argument("surfaceFromRaster: the maps' sizes disagree");
}

// `from`'s normals renormalised into `to` (the same array or one of the same size).
void renormalised(const std::vector<float>& from, std::vector<float>& to) {
  const size_t texels = from.size() / 3;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, texels, 4096), [&](const auto& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const float n[3] = {from[3 * t], from[3 * t + 1], from[3 * t + 2]};
      // A mean of unit normals of a hemisphere is never 0 (its z is > 0 wherever a
      // sub-sample is not on a rim); the guard keeps a degenerate texel flat, not NaN.
      const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      float* o = &to[3 * t];
      if (!(l > 1e-30f)) {
        o[0] = o[1] = 0;
        o[2] = 1;
        continue;
      }
      for (int k = 0; k < 3; ++k) o[k] = n[k] / l;
    }
  });
}

}  // namespace

SurfaceMap surfaceFromRaster(const RasterMaps& maps) {
  checkRasterSizes(maps);
  SurfaceMap s;
  s.width = maps.width;
  s.height = maps.rows;
  s.normal.resize(maps.normal.size());
  renormalised(maps.normal, s.normal);
  s.moments = maps.moments;
  return s;
}

SurfaceMap surfaceFromRaster(RasterMaps&& maps) {
  checkRasterSizes(maps);
  SurfaceMap s;
  s.width = maps.width;
  s.height = maps.rows;
  s.normal = std::move(maps.normal);
  renormalised(s.normal, s.normal);
  s.moments = std::move(maps.moments);
  maps.normal.clear();
  maps.moments.clear();
  return s;
}

MaterialMaps materialMaps(const SurfaceMap& map, const AsLobe& base) {
  const size_t texels = size_t(map.width) * size_t(map.height);
  if (map.normal.size() != 3 * texels)
    throw std::invalid_argument("materialMaps: the map's sizes disagree");
  if (map.moments.size() != 5 * texels || texels == 0)
    throw std::invalid_argument(
        "materialMaps: the map has no slope moments (rasterise with wantMoments)");
  if (!std::isfinite(base.ex) || !std::isfinite(base.ey) || !std::isfinite(base.rotation))
    throw std::invalid_argument("materialMaps: the base lobe's exponents must be finite");
  MaterialMaps out;
  out.width = map.width;
  out.height = map.height;
  out.lobe.resize(3 * texels);
  out.gltf.resize(4 * texels);
  const SlopeCovariance b = lobeCovariance(base);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, texels, 4096), [&](const auto& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const float* n = &map.normal[3 * t];
      const SlopeCovariance c =
          covarianceInNormalFrame(momentCovariance(&map.moments[5 * t]), {n[0], n[1], n[2]});
      const AsLobe l = lobeFromCovariance({b.xx + c.xx, b.yy + c.yy, b.xy + c.xy});
      const GltfLobe g = gltfLobe(l);
      float* o = &out.lobe[3 * t];
      o[0] = float(l.ex);
      o[1] = float(l.ey);
      o[2] = float(l.rotation);
      float* q = &out.gltf[4 * t];
      q[0] = float(g.roughness);
      q[1] = float(g.anisotropyStrength);
      q[2] = float(std::cos(g.direction));
      q[3] = float(std::sin(g.direction));
    }
  });
  return out;
}

}  // namespace scratch
