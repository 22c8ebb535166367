// Mip chains filtered for normals (MATH.md section 10.5): separable non-negative
// weights, so that every level's moments are a convex combination of the level above's
// and its covariances stay positive semi-definite.
#include "scratch/mips.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace scratch {

namespace {

struct Tap {
  int index;
  double weight;
};

// Per texel of the level below (side `to`), the texels of the level above (side `from`)
// it averages and their weights (summing to 1).
std::vector<std::vector<Tap>> taps(int from, int to, MipFilter filter) {
  std::vector<std::vector<Tap>> t(static_cast<size_t>(to));
  if (from == to) {  // a side of 1 stays 1
    for (int i = 0; i < to; ++i) t[size_t(i)] = {{i, 1.0}};
    return t;
  }
  if (filter == MipFilter::Tent) {
    // from = 2 to: texel i is centred between 2i and 2i + 1 (section 10.5).
    for (int i = 0; i < to; ++i) {
      auto wrap = [&](int k) { return (k % from + from) % from; };
      t[size_t(i)] = {
          {wrap(2 * i - 1), 0.125}, {2 * i, 0.375}, {2 * i + 1, 0.375}, {wrap(2 * i + 2), 0.125}};
    }
    return t;
  }
  // Box: texel i covers [i from / to, (i + 1) from / to) of the level above; in units of
  // 1 / to, [i from, (i + 1) from), and texel k of the level above [k to, (k + 1) to).
  for (int i = 0; i < to; ++i) {
    const int64_t lo = int64_t(i) * from, hi = lo + from;
    for (int64_t k = lo / to; k * to < hi; ++k) {
      const int64_t a = std::max(lo, k * to), b = std::min(hi, (k + 1) * to);
      if (b > a) t[size_t(i)].push_back({int(k), double(b - a) / double(from)});
    }
  }
  return t;
}

}  // namespace

int mipLevelCount(int width, int height) {
  const unsigned side = unsigned(std::max(width, height));
  return side == 0 ? 0 : int(std::bit_width(side));
}

int mipSide(int side, int level) {
  return std::max(1, side >> level);
}

SurfaceMap downsample(const SurfaceMap& map, const MipOptions& options) {
  const size_t texels = size_t(map.width) * size_t(map.height);
  if (map.width < 1 || map.height < 1 || map.normal.size() != 3 * texels ||
      (!map.moments.empty() && map.moments.size() != 5 * texels))
    throw std::invalid_argument("downsample: the map's sizes disagree");
  const int w = mipSide(map.width, 1), h = mipSide(map.height, 1);
  if (options.filter == MipFilter::Tent &&
      ((map.width > 1 && map.width % 2) || (map.height > 1 && map.height % 2)))
    throw std::invalid_argument(
        "downsample: the tent filter halves even sides only, and a level is " +
        std::to_string(map.width) + "×" + std::to_string(map.height) +
        " (the box filter takes any size)");
  const auto tx = taps(map.width, w, options.filter), ty = taps(map.height, h, options.filter);
  SurfaceMap out;
  out.width = w;
  out.height = h;
  out.normal.resize(3 * size_t(w) * size_t(h));
  const bool moments = !map.moments.empty();
  if (moments) out.moments.resize(5 * size_t(w) * size_t(h));
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int j = r.begin(); j != r.end(); ++j)
      for (int i = 0; i < w; ++i) {
        double n[3] = {0, 0, 0}, m[5] = {0, 0, 0, 0, 0};
        for (const Tap& b : ty[size_t(j)])
          for (const Tap& a : tx[size_t(i)]) {
            const double wt = a.weight * b.weight;
            const size_t s = size_t(b.index) * size_t(map.width) + size_t(a.index);
            for (int k = 0; k < 3; ++k) n[k] += wt * double(map.normal[3 * s + size_t(k)]);
            if (moments)
              for (int k = 0; k < 5; ++k) m[k] += wt * double(map.moments[5 * s + size_t(k)]);
          }
        const size_t t = size_t(j) * size_t(w) + size_t(i);
        // The mean of unit normals, renormalised; it is 0 only for normals that cancel
        // exactly (opposite rims), which is left flat (section 10.5).
        const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        float* o = &out.normal[3 * t];
        if (l > 1e-30) {
          for (int k = 0; k < 3; ++k) o[k] = float(n[k] / l);
        } else {
          o[0] = o[1] = 0;
          o[2] = 1;
        }
        if (moments)
          for (int k = 0; k < 5; ++k) out.moments[5 * t + size_t(k)] = float(m[k]);
      }
  });
  return out;
}

std::vector<SurfaceMap> surfaceMips(SurfaceMap base, const MipOptions& options) {
  const int count = mipLevelCount(base.width, base.height);
  std::vector<SurfaceMap> levels;
  levels.push_back(std::move(base));
  for (int l = 1; l < count; ++l) levels.push_back(downsample(levels.back(), options));
  return levels;
}

}  // namespace scratch
