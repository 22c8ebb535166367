// Level-0 maps consistent with an engine's box mips: MATH.md section 17.6.
#include "scratch/fit_mips.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace scratch {

namespace {

// One channel's pyramid, level l of (w >> l) × (h >> l) doubles.
using Pyramid = std::vector<std::vector<double>>;

// row(j) for the rows 0 .. h - 1, in parallel; rows are independent, so the result does
// not depend on the thread count.
template <class F>
void forRows(int h, F&& row) {
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j != r.end(); ++j) row(j);
  });
}

// The channel's solution (section 17.6) on levels 1 and up, x_1 .. x_{L-1}: with S_0 = y_0 and
// S_{k+1} = box(S_k) + y_{k+1} (the box means of b = Σ_l rep_l(y_l) on level k are S_k plus
// the coarser levels' targets, constant on each level-(k+1) block), x_{L-1} = S_{L-1} / L and x_k =
// up(x_{k+1}) + (S_k - up(box S_k)) / (k + 1). Level 0's x_0 = y_0 + up(x_1 - box y_0) is left to
// the caller, which writes it in place.
struct ChannelSolution {
  Pyramid x;        // x[k] for k >= 1 (x[0] empty)
  Pyramid boxOfY0;  // box(y_0) on level 1 (boxOfY0[1])
};

ChannelSolution solveChannel(const std::vector<std::vector<float>>& targets, int width, int height,
                             int channels, int c) {
  const int levels = int(targets.size());
  const auto w = [&](int l) { return width >> l; };
  const auto h = [&](int l) { return height >> l; };
  const auto y = [&](int l, size_t p) {
    return double(targets[size_t(l)][p * size_t(channels) + size_t(c)]);
  };
  // S_k for k >= 1, and box(y_0).
  Pyramid sum(static_cast<size_t>(levels));
  ChannelSolution out;
  out.boxOfY0.resize(2);
  out.boxOfY0[1].resize(size_t(w(1)) * size_t(h(1)));
  for (int k = 1; k < levels; ++k) {
    std::vector<double>& sk = sum[size_t(k)];
    sk.resize(size_t(w(k)) * size_t(h(k)));
    const int wa = w(k - 1);
    forRows(h(k), [&](int j) {
      const size_t r0 = size_t(2 * j) * size_t(wa), r1 = r0 + size_t(wa);
      for (int i = 0; i < w(k); ++i) {
        const size_t a = size_t(2 * i), p = size_t(j) * size_t(w(k)) + size_t(i);
        double b;
        if (k == 1) {
          b = 0.25 * ((y(0, r0 + a) + y(0, r0 + a + 1)) + (y(0, r1 + a) + y(0, r1 + a + 1)));
          out.boxOfY0[1][p] = b;
        } else {
          const std::vector<double>& s = sum[size_t(k - 1)];
          b = 0.25 * ((s[r0 + a] + s[r0 + a + 1]) + (s[r1 + a] + s[r1 + a + 1]));
        }
        sk[p] = b + y(k, p);
      }
    });
  }
  // The pull-push down to level 1: each Haar detail of b divided by the number of levels
  // that see it.
  out.x.resize(static_cast<size_t>(levels));
  std::vector<double>& top = out.x[size_t(levels - 1)];
  top = sum[size_t(levels - 1)];
  for (double& v : top) v /= double(levels);
  for (int k = levels - 2; k >= 1; --k) {
    std::vector<double>& xk = out.x[size_t(k)];
    xk.resize(size_t(w(k)) * size_t(h(k)));
    const std::vector<double>& sk = sum[size_t(k)];
    const std::vector<double>& xp = out.x[size_t(k + 1)];
    const double n = double(k + 1);
    const int wk = w(k), wp = w(k + 1);
    forRows(h(k) / 2, [&](int jp) {
      for (int ip = 0; ip < wp; ++ip) {
        const size_t q = size_t(jp) * size_t(wp) + size_t(ip);
        const size_t r0 = size_t(2 * jp) * size_t(wk) + size_t(2 * ip), r1 = r0 + size_t(wk);
        const double mean = 0.25 * ((sk[r0] + sk[r0 + 1]) + (sk[r1] + sk[r1 + 1]));
        for (size_t p : {r0, r0 + 1, r1, r1 + 1}) xk[p] = xp[q] + (sk[p] - mean) / n;
      }
    });
  }
  return out;
}

}  // namespace

int boxMipLevels(int width, int height) {
  if (width < 1 || height < 1) return 0;
  int levels = 1;
  for (; width % 2 == 0 && height % 2 == 0; width /= 2, height /= 2) ++levels;
  return levels;
}

std::vector<float> mipConsistentBase(const std::vector<std::vector<float>>& targets, int width,
                                     int height, int channels, const std::vector<int>& fitted,
                                     float lo, float hi) {
  const int levels = int(targets.size());
  if (levels < 1 || levels > boxMipLevels(width, height) || channels < 1)
    throw std::invalid_argument("mipConsistentBase: " + std::to_string(levels) + " levels for a " +
                                std::to_string(width) + "×" + std::to_string(height) +
                                " map (2×2 halving reaches " +
                                std::to_string(boxMipLevels(width, height)) + ")");
  for (int l = 0; l < levels; ++l)
    if (targets[size_t(l)].size() != size_t(width >> l) * size_t(height >> l) * size_t(channels))
      throw std::invalid_argument("mipConsistentBase: level " + std::to_string(l) +
                                  "'s size disagrees with the map's");
  for (int c : fitted)
    if (c < 0 || c >= channels)
      throw std::invalid_argument("mipConsistentBase: no channel " + std::to_string(c));
  std::vector<float> out = targets[0];
  if (levels == 1) {
    for (int c : fitted)
      for (size_t p = size_t(c); p < out.size(); p += size_t(channels))
        out[p] = std::clamp(out[p], lo, hi);
    return out;
  }
  for (int c : fitted) {
    const ChannelSolution x = solveChannel(targets, width, height, channels, c);
    const std::vector<double>& x1 = x.x[1];
    const std::vector<double>& b1 = x.boxOfY0[1];
    const int w1 = width >> 1;
    // x_0 = y_0 + up(x_1 - box y_0).
    forRows(height, [&](int j) {
      for (int i = 0; i < width; ++i) {
        const size_t p = (size_t(j) * size_t(width) + size_t(i)) * size_t(channels) + size_t(c);
        const size_t q = size_t(j / 2) * size_t(w1) + size_t(i / 2);
        out[p] = std::clamp(float(double(targets[0][p]) + (x1[q] - b1[q])), lo, hi);
      }
    });
  }
  return out;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// One Gaussian of a mixture, in macro slopes.
struct Component {
  double mx = 0, my = 0;
  SlopeCovariance s;
};

SlopeCovariance inverse(const SlopeCovariance& a, double det) {
  return {a.yy / det, a.xx / det, -a.xy / det};
}

// ∫ q² - 2 ∫ p q for q = N(m, K) and the equal-weight mixture p of `c`: the L2 distance
// less ∫ p², which does not depend on K (section 17.6).
double l2Objective(const Component* c, int count, double mx, double my, const SlopeCovariance& k) {
  double pq = 0;
  for (int j = 0; j < count; ++j) {
    const SlopeCovariance a = {c[j].s.xx + k.xx, c[j].s.yy + k.yy, c[j].s.xy + k.xy};
    const double da = std::max(a.xx * a.yy - a.xy * a.xy, 1e-300);
    const double dx = c[j].mx - mx, dy = c[j].my - my;
    const double q = (a.yy * dx * dx - 2 * a.xy * dx * dy + a.xx * dy * dy) / da;
    pq += std::exp(-0.5 * q) / (2 * kPi * std::sqrt(da));
  }
  const double dk = std::max(k.xx * k.yy - k.xy * k.xy, 1e-300);
  return 1 / (4 * kPi * std::sqrt(dk)) - 2 * pq / count;
}

// The fixed point K = (8π sqrt|K| R)⁻¹ of the L2 normal equations (section 17.6), R =
// Σ_j w_j N(d_j; 0, A_j) A_j⁻¹ (A_j - d_j d_jᵀ) A_j⁻¹ with A_j = S_j + K, d_j = μ_j - m,
// `steps` times from k, each step limited to glTF's range. A step with no minimum in
// reach (R not positive) stops it.
SlopeCovariance l2Steps(const Component* c, int count, double mx, double my, SlopeCovariance k,
                        int steps) {
  const double w = 1.0 / count;
  for (int step = 0; step < steps; ++step) {
    SlopeCovariance r;
    for (int j = 0; j < count; ++j) {
      const SlopeCovariance a = {c[j].s.xx + k.xx, c[j].s.yy + k.yy, c[j].s.xy + k.xy};
      const double da = a.xx * a.yy - a.xy * a.xy;
      if (!(da > 0)) return k;
      const SlopeCovariance ai = inverse(a, da);
      const double dx = c[j].mx - mx, dy = c[j].my - my;
      // A⁻¹ d, and N(d; 0, A).
      const double ux = ai.xx * dx + ai.xy * dy, uy = ai.xy * dx + ai.yy * dy;
      const double n = w * std::exp(-0.5 * (dx * ux + dy * uy)) / (2 * kPi * std::sqrt(da));
      // A⁻¹ (A - d dᵀ) A⁻¹ = A⁻¹ - (A⁻¹ d)(A⁻¹ d)ᵀ.
      r.xx += n * (ai.xx - ux * ux);
      r.yy += n * (ai.yy - uy * uy);
      r.xy += n * (ai.xy - ux * uy);
    }
    const double dk = k.xx * k.yy - k.xy * k.xy, f = 8 * kPi * std::sqrt(std::max(dk, 0.0));
    const SlopeCovariance p = {f * r.xx, f * r.yy, f * r.xy};
    const double dp = p.xx * p.yy - p.xy * p.xy;
    if (!(dp > 0) || !(p.xx > 0)) return k;
    const SlopeCovariance next = inverse(p, dp);
    k = clampedToGltf(next);
  }
  return k;
}

// The N(m, K) closest in L2 to the equal-weight mixture of `c` (section 17.6): the fixed
// point from one of two starts, the mixture's second moment about m (near the optimum where
// offsets dominate) and the mean of the components' covariances weighted by how near m
// each lies in its own spread, exp(-½ dᵀ (2 S)⁻¹ d) (near it where a narrow peak does):
// from the one of lower objective.
SlopeCovariance l2Fit(const Component* c, int count, double mx, double my) {
  constexpr int kSteps = 4;
  const double w = 1.0 / count;
  SlopeCovariance moment, spread;
  double near = 0;
  for (int j = 0; j < count; ++j) {
    const SlopeCovariance& s = c[j].s;
    const double dx = c[j].mx - mx, dy = c[j].my - my;
    moment.xx += w * (s.xx + dx * dx);
    moment.yy += w * (s.yy + dy * dy);
    moment.xy += w * (s.xy + dx * dy);
    const double ds = std::max(s.xx * s.yy - s.xy * s.xy, 1e-300);
    const double q = (s.yy * dx * dx - 2 * s.xy * dx * dy + s.xx * dy * dy) / ds;
    const double nu = std::exp(-0.25 * q);
    spread.xx += nu * s.xx;
    spread.yy += nu * s.yy;
    spread.xy += nu * s.xy;
    near += nu;
  }
  spread =
      near > 0 ? SlopeCovariance{spread.xx / near, spread.yy / near, spread.xy / near} : moment;
  const SlopeCovariance a = clampedToGltf(moment), b = clampedToGltf(spread);
  return l2Steps(c, count, mx, my,
                 l2Objective(c, count, mx, my, b) < l2Objective(c, count, mx, my, a) ? b : a,
                 kSteps);
}

void writeGltf(const GltfLobe& g, float* q) {
  q[0] = float(g.roughness);
  q[1] = float(g.anisotropyStrength);
  q[2] = float(std::cos(g.direction));
  q[3] = float(std::sin(g.direction));
}

}  // namespace

std::vector<std::vector<float>> levelFits(const std::vector<SurfaceMap>& chain, const AsLobe& base,
                                          LevelLobe lobe, const std::vector<float>* level0) {
  if (chain.empty()) throw std::invalid_argument("levelFits: no levels");
  const SurfaceMap& top = chain[0];
  std::vector<std::vector<float>> out;
  if (level0)
    out.push_back(*level0);
  else if (lobe == LevelLobe::AboutNormal)
    out.push_back(materialMaps(top, base).gltf);
  else
    out.push_back(
        fitStockMaps(top, base,
                     lobe == LevelLobe::Extension ? StockModel::Extension : StockModel::Isotropic)
            .gltf);
  const bool aboutNormal = lobe != LevelLobe::Extension;
  // Level 0's targets as components, in macro slopes.
  const SlopeCovariance b = lobeCovariance(base);
  std::vector<Component> below(size_t(top.width) * size_t(top.height));
  tbb::parallel_for(size_t(0), below.size(), [&](size_t t) {
    const TexelTarget target = texelTarget(&top.normal[3 * t], &top.moments[5 * t], b);
    below[t] = {target.mx, target.my, target.macro};
  });
  const size_t levels = std::min(chain.size(), size_t(boxMipLevels(top.width, top.height)));
  for (size_t l = 1; l < levels; ++l) {
    const SurfaceMap& level = chain[l];
    const int w = level.width, h = level.height, wa = chain[l - 1].width;
    if (chain[l - 1].width != 2 * w || chain[l - 1].height != 2 * h)
      throw std::invalid_argument("levelFits: level " + std::to_string(l) +
                                  " is not a 2×2 halving of the level above");
    std::vector<Component> fits(size_t(w) * size_t(h));
    std::vector<float> gltf(4 * fits.size());
    forRows(h, [&](int j) {
      for (int i = 0; i < w; ++i) {
        const size_t t = size_t(j) * size_t(w) + size_t(i);
        const size_t r0 = size_t(2 * j) * size_t(wa) + size_t(2 * i), r1 = r0 + size_t(wa);
        const Component c[4] = {below[r0], below[r0 + 1], below[r1], below[r1 + 1]};
        const float* n = &level.normal[3 * t];
        const double mx = aboutNormal ? n[0] / n[2] : 0, my = aboutNormal ? n[1] / n[2] : 0;
        // Isotropic: the lobe about the normal, read as its total variance (as level 0's,
        // section 17.4).
        const SlopeCovariance k = l2Fit(c, 4, mx, my);
        fits[t] = {mx, my, k};
        float* q = &gltf[4 * t];
        if (lobe == LevelLobe::Extension) {
          writeGltf(gltfLobe(lobeFromCovariance(k)), q);
          continue;
        }
        // Back into the frame about the level's normal: S' = J K Jᵀ (section 10.3).
        const NormalFrameJacobian jn = normalFrameJacobian({n[0], n[1], n[2]});
        const double a11 = jn.j11 * k.xx + jn.j12 * k.xy, a12 = jn.j11 * k.xy + jn.j12 * k.yy;
        const double a21 = jn.j21 * k.xx + jn.j22 * k.xy, a22 = jn.j21 * k.xy + jn.j22 * k.yy;
        const SlopeCovariance sn = {a11 * jn.j11 + a12 * jn.j12, a21 * jn.j21 + a22 * jn.j22,
                                    a11 * jn.j21 + a12 * jn.j22};
        if (lobe == LevelLobe::Isotropic)
          writeGltf({std::sqrt(std::min(std::sqrt(std::max(sn.xx + sn.yy, 0.0)), 1.0)), 0, 0}, q);
        else
          writeGltf(gltfLobe(lobeFromCovariance(sn)), q);
      }
    });
    below = std::move(fits);
    out.push_back(std::move(gltf));
  }
  return out;
}

FittedMaps fitMipConsistent(const std::vector<SurfaceMap>& chain, const AsLobe& base) {
  if (chain.empty()) throw std::invalid_argument("fitMipConsistent: no levels");
  FittedMaps f = fitForStockEngine(chain[0], base);
  if (chain.size() < 2 || boxMipLevels(chain[0].width, chain[0].height) < 2) return f;
  std::vector<std::vector<float>> targets = levelFits(
      chain, base, f.model == StockModel::Extension ? LevelLobe::Extension : LevelLobe::Isotropic,
      &f.gltf);
  // The direction as the file holds it: relative to the material's rotation (the base
  // lobe's rougher axis), an axis folded onto the half circle about it (section 17.6).
  const double rotation = gltfLobe(base).direction;
  const std::vector<float> own = targets[0];
  for (std::vector<float>& level : targets)
    tbb::parallel_for(size_t(0), level.size() / 4, [&](size_t t) {
      double a = std::atan2(double(level[4 * t + 3]), double(level[4 * t + 2])) - rotation;
      a -= kPi * std::round(a / kPi);
      level[4 * t + 2] = float(std::cos(a));
      level[4 * t + 3] = float(std::sin(a));
    });
  // Roughness and strength in [0, 1], the direction's two components in [-1, 1], as the
  // engine averages them (it normalises the mean of its RG); the direction turned back.
  std::vector<float> x = mipConsistentBase(targets, f.width, f.height, 4, {0, 1}, 0.0f, 1.0f);
  const std::vector<float> d =
      mipConsistentBase(targets, f.width, f.height, 4, {2, 3}, -1.0f, 1.0f);
  const double c = std::cos(rotation), sn = std::sin(rotation);
  for (size_t t = 0; t < x.size() / 4; ++t) {
    const double dx = d[4 * t + 2], dy = d[4 * t + 3];
    // Left as level 0's: its own (cos, sin), bit for bit.
    const bool kept =
        d[4 * t + 2] == targets[0][4 * t + 2] && d[4 * t + 3] == targets[0][4 * t + 3];
    x[4 * t + 2] = kept ? own[4 * t + 2] : float(c * dx - sn * dy);
    x[4 * t + 3] = kept ? own[4 * t + 3] : float(sn * dx + c * dy);
  }
  f.gltf = std::move(x);
  return f;
}

}  // namespace scratch
