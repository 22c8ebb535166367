// Ambient occlusion of a periodic height field (occlusion.h), traced through RayScene.
#include "reference/occlusion.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "embree/ray_scene.h"
#include "scratch/hash.h"

namespace render {

namespace {

double uniform(uint64_t& state) {
  state = scratch::splitMix64(state);
  return double(state >> 11) * 0x1.0p-53;
}

int wrap(int i, int n) {
  return ((i % n) + n) % n;
}

}  // namespace

std::vector<float> ambientOcclusion(const OcclusionInput& in) {
  if (in.width < 1 || in.height < 1 || in.rays < 1)
    throw std::invalid_argument("ambientOcclusion: a size and a ray count of at least 1");
  const int w = in.width, h = in.height;
  // The tile and a margin of `reach` around it, the field repeated: vertex (i, j) at the
  // centre of texel (i - mx, j - my), wrapped.
  const int mx = int(std::ceil(in.reach * w)) + 1, my = int(std::ceil(in.reach * h)) + 1;
  HeightGrid grid;
  grid.spacingX = 1.0 / w;
  grid.spacingY = 1.0 / h;
  grid.originX = (0.5 - mx) / w;
  grid.originY = (0.5 - my) / h;
  grid.verticesX = w + 2 * mx;
  grid.verticesY = h + 2 * my;
  grid.height = [&](int i, int j) {
    return in.heights[size_t(wrap(j - my, h)) * size_t(w) + size_t(wrap(i - mx, w))];
  };
  const std::unique_ptr<RayScene> scene = RayScene::fromHeightGrid(grid);

  std::vector<float> out(size_t(w) * size_t(h));
  std::atomic<bool> stop{false};
  std::atomic<int> rowsDone{0};
  const double eps = 1e-4 * std::min(grid.spacingX, grid.spacingY);
  tbb::parallel_for(0, h, [&](int y) {
    if (stop) return;
    const DenormalsOff denormals;
    for (int x = 0; x < w; ++x) {
      const size_t t = size_t(y) * size_t(w) + size_t(x);
      const float* n = &in.normals[3 * t];
      // A frame about the normal (Duff et al. 2017, "Building an orthonormal basis").
      const double sign = std::copysign(1.0, double(n[2]));
      const double a = -1 / (sign + n[2]), b = n[0] * n[1] * a;
      const double tx[3] = {1 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
      const double ty[3] = {b, sign + n[1] * n[1] * a, -double(n[1])};
      uint64_t state = scratch::splitMix64(in.seed ^ scratch::splitMix64(t));
      int open = 0;
      for (int k = 0; k < in.rays; ++k) {
        // Cosine-weighted, stratified in the ray index's share of the unit square.
        const double u1 = (k + uniform(state)) / in.rays, u2 = uniform(state);
        const double r = std::sqrt(u1), phi = 2 * std::numbers::pi * u2;
        const double lx = r * std::cos(phi), ly = r * std::sin(phi), lz = std::sqrt(1 - u1);
        Ray ray;
        for (int c = 0; c < 3; ++c) ray.dir[c] = float(lx * tx[c] + ly * ty[c] + lz * n[c]);
        ray.org[0] = float((x + 0.5) / w);
        ray.org[1] = float((y + 0.5) / h);
        ray.org[2] = float(in.heights[t] + eps);
        ray.tNear = float(eps);
        ray.tFar = float(in.reach);
        open += !scene->occluded(ray);
      }
      out[t] = float(double(open) / in.rays);
    }
    const int done = ++rowsDone;
    if (in.progress && !in.progress(double(done) / h)) stop = true;
  });
  if (stop) return {};
  return out;
}

std::vector<std::vector<float>> occlusionMips(std::vector<float> level0, int width, int height) {
  std::vector<std::vector<float>> chain;
  chain.push_back(std::move(level0));
  int w = width, h = height;
  while (w > 1 || h > 1) {
    const int w2 = std::max(1, w / 2), h2 = std::max(1, h / 2);
    const std::vector<float>& up = chain.back();
    std::vector<float> level(size_t(w2) * size_t(h2));
    // Each texel's footprint [i w / w2, (i + 1) w / w2) on the level above, weighted by
    // its overlap with each texel there.
    const auto weights = [](int i, int from, int to, int k) {
      const double lo = double(i) * from / to, hi = double(i + 1) * from / to;
      return std::max(0.0, std::min(hi, double(k + 1)) - std::max(lo, double(k))) / (hi - lo);
    };
    for (int y = 0; y < h2; ++y)
      for (int x = 0; x < w2; ++x) {
        double sum = 0;
        const int x0 = int(double(x) * w / w2), y0 = int(double(y) * h / h2);
        for (int ky = y0; ky < std::min(h, y0 + 3); ++ky)
          for (int kx = x0; kx < std::min(w, x0 + 3); ++kx)
            sum += weights(x, w, w2, kx) * weights(y, h, h2, ky) *
                   up[size_t(ky) * size_t(w) + size_t(kx)];
        level[size_t(y) * size_t(w2) + size_t(x)] = float(sum);
      }
    chain.push_back(std::move(level));
    w = w2;
    h = h2;
  }
  return chain;
}

}  // namespace render
