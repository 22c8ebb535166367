// glTF maps fitted for a stock engine: MATH.md section 17.
#include "scratch/fit.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace scratch {

namespace {

// The largest slope variance glTF holds per axis: α = 1, σ² = α² / 2 (section 10.2).
constexpr double kMaxGltfVariance = 0.5;

double det(const SlopeCovariance& c) {
  return c.xx * c.yy - c.xy * c.xy;
}

// ∫ (p - q)² / ∫ p² for the 2D Gaussians p = N(μ, s) and q = N(0, k) (section 17.3):
// ∫ p² = 1 / (4π sqrt|s|), ∫ p q = N(μ; 0, s + k).
double relativeL2(double mx, double my, const SlopeCovariance& s, const SlopeCovariance& k) {
  const SlopeCovariance sum = {s.xx + k.xx, s.yy + k.yy, s.xy + k.xy};
  const double ds = std::max(det(s), 1e-300), dk = std::max(det(k), 1e-300);
  const double dsum = std::max(det(sum), 1e-300);
  // μᵀ (s + k)⁻¹ μ.
  const double q = (sum.yy * mx * mx - 2 * sum.xy * mx * my + sum.xx * my * my) / dsum;
  return std::max(0.0, 1 + std::sqrt(ds / dk) - 4 * std::sqrt(ds / dsum) * std::exp(-0.5 * q));
}

void writeLobe(const GltfLobe& g, float* q) {
  q[0] = float(g.roughness);
  q[1] = float(g.anisotropyStrength);
  q[2] = float(std::cos(g.direction));
  q[3] = float(std::sin(g.direction));
}

}  // namespace

SlopeCovariance clampedToGltf(const SlopeCovariance& c) {
  const double m = 0.5 * (c.xx + c.yy), d = 0.5 * (c.xx - c.yy);
  const double r = std::hypot(d, c.xy);
  const double hi = std::min(m + r, kMaxGltfVariance), lo = std::min(m - r, kMaxGltfVariance);
  if (r <= 0) return {hi, hi, 0};
  // The projector on λ+'s axis is (I + (c - m I) / r) / 2.
  const double px = 0.5 * (1 + d / r), py = 0.5 * (1 - d / r), pxy = 0.5 * c.xy / r;
  return {lo + (hi - lo) * px, lo + (hi - lo) * py, (hi - lo) * pxy};
}

TexelTarget texelTarget(const float* n, const float* moments, const SlopeCovariance& b) {
  const Vec3 nv{n[0], n[1], n[2]};
  TexelTarget t;
  // The widened lobe about n̄ in its frame, S' = Σ + J C Jᵀ (section 10.3).
  const SlopeCovariance c = covarianceInNormalFrame(momentCovariance(moments), nv);
  const SlopeCovariance sn = {b.xx + c.xx, b.yy + c.yy, b.xy + c.xy};
  t.inNormalFrame = sn;
  // The same lobe in macro slopes: mean s̄, covariance J⁻¹ S' J⁻ᵀ (section 17.2).
  const NormalFrameJacobian j = normalFrameJacobian(nv);
  const double dj = j.j11 * j.j22 - j.j12 * j.j21;
  const double i11 = j.j22 / dj, i12 = -j.j12 / dj, i21 = -j.j21 / dj, i22 = j.j11 / dj;
  const double a11 = i11 * sn.xx + i12 * sn.xy, a12 = i11 * sn.xy + i12 * sn.yy;
  const double a21 = i21 * sn.xx + i22 * sn.xy, a22 = i21 * sn.xy + i22 * sn.yy;
  t.macro = {a11 * i11 + a12 * i12, a21 * i21 + a22 * i22, a11 * i21 + a12 * i22};
  t.mx = nv.x / nv.z;
  t.my = nv.y / nv.z;
  return t;
}

FittedMaps fitStockMaps(const SurfaceMap& map, const AsLobe& base, StockModel model) {
  const size_t texels = size_t(map.width) * size_t(map.height);
  if (map.normal.size() != 3 * texels)
    throw std::invalid_argument("fitStockMaps: the map's sizes disagree");
  if (map.moments.size() != 5 * texels || texels == 0)
    throw std::invalid_argument(
        "fitStockMaps: the map has no slope moments (rasterise with wantMoments)");
  if (!std::isfinite(base.ex) || !std::isfinite(base.ey) || !std::isfinite(base.rotation))
    throw std::invalid_argument("fitStockMaps: the base lobe's exponents must be finite");
  FittedMaps out;
  out.width = map.width;
  out.height = map.height;
  out.model = model;
  out.gltf.resize(4 * texels);
  const SlopeCovariance b = lobeCovariance(base);
  // Fixed blocks, summed in order: the error does not depend on the thread count.
  constexpr size_t kBlock = 4096;
  const size_t blocks = (texels + kBlock - 1) / kBlock;
  std::vector<double> extErr(blocks), isoErr(blocks);
  tbb::parallel_for(size_t(0), blocks, [&](size_t blk) {
    double se = 0, si = 0;
    for (size_t t = blk * kBlock, end = std::min(texels, t + kBlock); t < end; ++t) {
      const TexelTarget target = texelTarget(&map.normal[3 * t], &map.moments[5 * t], b);
      const SlopeCovariance &sn = target.inNormalFrame, &sg = target.macro;
      const double mx = target.mx, my = target.my;
      // Extension: one lobe about z of the target's second moment about z.
      const SlopeCovariance k = {sg.xx + mx * mx, sg.yy + my * my, sg.xy + mx * my};
      se += relativeL2(mx, my, sg, clampedToGltf(k));
      // Isotropic about ñ = n̄: the variance of the target's trace (section 10.7).
      const double v = 0.5 * (sn.xx + sn.yy);
      const double vc = std::min(v, kMaxGltfVariance);
      si += relativeL2(0, 0, sn, {vc, vc, 0});
      float* q = &out.gltf[4 * t];
      if (model == StockModel::Extension) {
        writeLobe(gltfLobe(lobeFromCovariance(k)), q);
      } else {
        const double alpha = std::min(std::sqrt(2 * std::max(v, 0.0)), 1.0);
        writeLobe({std::sqrt(alpha), 0, 0}, q);
      }
    }
    extErr[blk] = se;
    isoErr[blk] = si;
  });
  for (size_t k = 0; k < blocks; ++k) {
    out.extensionError += extErr[k];
    out.isotropicError += isoErr[k];
  }
  out.extensionError /= double(texels);
  out.isotropicError /= double(texels);
  return out;
}

StockModel chooseStockModel(const FittedMaps& f) {
  return f.isotropicError < f.extensionError ? StockModel::Isotropic : StockModel::Extension;
}

FittedMaps fitForStockEngine(const SurfaceMap& map, const AsLobe& base) {
  FittedMaps f = fitStockMaps(map, base, StockModel::Extension);
  if (chooseStockModel(f) == StockModel::Isotropic)
    f = fitStockMaps(map, base, StockModel::Isotropic);
  return f;
}

std::vector<FittedMaps> fitStockMips(const std::vector<SurfaceMap>& chain, const AsLobe& base,
                                     StockModel model) {
  std::vector<FittedMaps> out;
  out.reserve(chain.size());
  for (const SurfaceMap& level : chain) out.push_back(fitStockMaps(level, base, model));
  return out;
}

}  // namespace scratch
