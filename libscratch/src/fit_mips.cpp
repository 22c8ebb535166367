// Level-0 maps consistent with an engine's box mips: MATH.md section 17.6.
#include "scratch/fit_mips.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace scratch {

namespace {

// One channel's pyramid, level l of (w >> l) × (h >> l) doubles.
using Pyramid = std::vector<std::vector<double>>;

// Per row of level l (width w), in parallel; rows are independent, so the result does not
// depend on the thread count.
template <class F>
void forRows(int h, F&& row) {
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j != r.end(); ++j) row(j);
  });
}

// The channel's solution (section 17.6): b = Σ_l rep_l(y_l), β_l its box means, then
// x_{L-1} = β_{L-1} / L and x_k = up(x_{k+1}) + (β_k - up(β_{k+1})) / (k + 1).
std::vector<double> solveChannel(const std::vector<std::vector<float>>& targets, int width,
                                 int height, int channels, int c) {
  const int levels = int(targets.size());
  const auto w = [&](int l) { return width >> l; };
  const auto h = [&](int l) { return height >> l; };
  // b, pushed down from the coarsest level: acc_l = y_l + up(acc_{l+1}).
  std::vector<double> acc(size_t(w(levels - 1)) * size_t(h(levels - 1)));
  for (size_t p = 0; p < acc.size(); ++p)
    acc[p] = double(targets[size_t(levels - 1)][p * size_t(channels) + size_t(c)]);
  for (int l = levels - 2; l >= 0; --l) {
    std::vector<double> next(size_t(w(l)) * size_t(h(l)));
    const std::vector<float>& y = targets[size_t(l)];
    forRows(h(l), [&](int j) {
      for (int i = 0; i < w(l); ++i) {
        const size_t p = size_t(j) * size_t(w(l)) + size_t(i);
        next[p] = double(y[p * size_t(channels) + size_t(c)]) +
                  acc[size_t(j / 2) * size_t(w(l + 1)) + size_t(i / 2)];
      }
    });
    acc = std::move(next);
  }
  // β_0 = b, β_{l+1} = box(β_l).
  Pyramid beta(static_cast<size_t>(levels));
  beta[0] = std::move(acc);
  for (int l = 1; l < levels; ++l) {
    std::vector<double>& out = beta[size_t(l)];
    const std::vector<double>& in = beta[size_t(l - 1)];
    out.resize(size_t(w(l)) * size_t(h(l)));
    forRows(h(l), [&](int j) {
      const size_t r0 = size_t(2 * j) * size_t(w(l - 1)), r1 = r0 + size_t(w(l - 1));
      for (int i = 0; i < w(l); ++i) {
        const size_t a = size_t(2 * i);
        out[size_t(j) * size_t(w(l)) + size_t(i)] =
            0.25 * ((in[r0 + a] + in[r0 + a + 1]) + (in[r1 + a] + in[r1 + a + 1]));
      }
    });
  }
  // The pull-push down: each Haar detail of b divided by the number of levels that see it.
  std::vector<double> x = beta[size_t(levels - 1)];
  for (double& v : x) v /= double(levels);
  for (int k = levels - 2; k >= 0; --k) {
    std::vector<double> next(size_t(w(k)) * size_t(h(k)));
    const std::vector<double>& bk = beta[size_t(k)];
    const std::vector<double>& bp = beta[size_t(k + 1)];
    const double n = double(k + 1);
    forRows(h(k), [&](int j) {
      for (int i = 0; i < w(k); ++i) {
        const size_t p = size_t(j) * size_t(w(k)) + size_t(i);
        const size_t q = size_t(j / 2) * size_t(w(k + 1)) + size_t(i / 2);
        next[p] = x[q] + (bk[p] - bp[q]) / n;
      }
    });
    x = std::move(next);
  }
  return x;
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
  for (int c : fitted) {
    const std::vector<double> x = solveChannel(targets, width, height, channels, c);
    for (size_t p = 0; p < x.size(); ++p)
      out[p * size_t(channels) + size_t(c)] = std::clamp(float(x[p]), lo, hi);
  }
  return out;
}

FittedMaps fitMipConsistent(const std::vector<SurfaceMap>& chain, const AsLobe& base) {
  if (chain.empty()) throw std::invalid_argument("fitMipConsistent: no levels");
  FittedMaps f = fitForStockEngine(chain[0], base);
  const int levels = std::min(int(chain.size()), boxMipLevels(chain[0].width, chain[0].height));
  if (levels < 2) return f;
  std::vector<std::vector<float>> targets(static_cast<size_t>(levels));
  targets[0] = std::move(f.gltf);
  for (int l = 1; l < levels; ++l)
    targets[size_t(l)] = fitStockMaps(chain[size_t(l)], base, f.model).gltf;
  // Roughness and strength, as the engine averages them; the direction is level 0's
  // (an engine normalises the mean of its RG, section 17.6).
  f.gltf = mipConsistentBase(targets, f.width, f.height, 4, {0, 1}, 0.0f, 1.0f);
  return f;
}

}  // namespace scratch
