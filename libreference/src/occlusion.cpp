// Ambient occlusion of a periodic height field (occlusion.h): horizons (occlusion_horizon.cpp),
// a cell march, or Embree.
#include "reference/occlusion.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "embree/ray_scene.h"
#include "occlusion_horizon.h"
#include "scratch/hash.h"

namespace render {

namespace {

double uniform(uint64_t& state) {
  state = scratch::splitMix64(state);
  return double(state >> 11) * 0x1.0p-53;
}

// The periodic field as Embree's grid sees it (MATH.md section 10.9): vertex (i, j) at the
// centre of texel (i, j), cell (i, j) between vertices i..i+1 and j..j+1, its two triangles
// (v00, v10, v01) and (v11, v01, v10), and each cell's highest vertex.
class Field {
 public:
  explicit Field(const OcclusionInput& in) : w_(in.width), h_(in.height), z_(in.heights) {
    highest_.resize(size_t(w_) * size_t(h_));
    tbb::parallel_for(0, h_, [&](int j) {
      for (int i = 0; i < w_; ++i) {
        const Cell c = cell(i, j);
        highest_[size_t(j) * size_t(w_) + size_t(i)] = std::max({c.z00, c.z10, c.z01, c.z11});
      }
    });
  }

  // Whether the ray from vertex (x, y), height z0, along d (texel units across, tile units
  // up: t is the ray's length in tile units) meets the surface for t in [tNear, tFar]: a
  // 2D DDA over the cells it crosses, each cell whose highest vertex lies below the ray
  // skipped, the others tested exactly (the ray's height minus the surface's is linear on
  // each triangle).
  bool occluded(int x, int y, double z0, const double d[3], double tNear, double tFar) const {
    const double du = d[0], dv = d[1], dz = d[2];
    const int su = du >= 0 ? 1 : -1, sv = dv >= 0 ? 1 : -1;
    int cx = du >= 0 ? x : x - 1, cy = dv >= 0 ? y : y - 1;  // the cell, unwrapped
    int wx = wrap(cx, w_), wy = wrap(cy, h_);
    const double inf = std::numeric_limits<double>::infinity();
    const double stepU = du != 0 ? 1 / std::abs(du) : inf, stepV = dv != 0 ? 1 / std::abs(dv) : inf;
    double nextU = stepU, nextV = stepV;  // the origin lies on both cells' boundaries
    double t0 = tNear;
    while (t0 < tFar) {
      const double t1 = std::min({nextU, nextV, tFar});
      const double zLow = z0 + dz * (dz >= 0 ? t0 : t1);
      if (zLow <= highest_[size_t(wy) * size_t(w_) + size_t(wx)] &&
          hits(cell(wx, wy), x - cx, y - cy, du, dv, z0, dz, t0, t1))
        return true;
      t0 = t1;
      if (nextU < nextV) {
        nextU += stepU;
        cx += su;
        wx += su;
        wx = wx == w_ ? 0 : wx < 0 ? w_ - 1 : wx;
      } else {
        nextV += stepV;
        cy += sv;
        wy += sv;
        wy = wy == h_ ? 0 : wy < 0 ? h_ - 1 : wy;
      }
    }
    return false;
  }

 private:
  struct Cell {
    float z00, z10, z01, z11;
  };
  Cell cell(int i, int j) const {
    const int i1 = i + 1 == w_ ? 0 : i + 1, j1 = j + 1 == h_ ? 0 : j + 1;
    const size_t r0 = size_t(j) * size_t(w_), r1 = size_t(j1) * size_t(w_);
    return {z_[r0 + size_t(i)], z_[r0 + size_t(i1)], z_[r1 + size_t(i)], z_[r1 + size_t(i1)]};
  }
  // The ray's height minus the surface's at the cell's local coordinates (a, b).
  static double gap(const Cell& c, double a, double b, double z) {
    const double s = a + b <= 1 ? c.z00 + a * (c.z10 - c.z00) + b * (c.z01 - c.z00)
                                : c.z11 + (1 - a) * (c.z01 - c.z11) + (1 - b) * (c.z10 - c.z11);
    return z - s;
  }
  // Whether the gap reaches 0 for t in [t0, t1], the ray's origin at (ax, by) in the
  // cell's local coordinates: at either end or where it crosses the diagonal a + b = 1.
  static bool hits(const Cell& c, int ax, int by, double du, double dv, double z0, double dz,
                   double t0, double t1) {
    const auto at = [&](double t) { return gap(c, ax + du * t, by + dv * t, z0 + dz * t); };
    if (at(t0) <= 0 || at(t1) <= 0) return true;
    const double rate = du + dv;
    if (rate == 0) return false;
    const double tc = (1 - ax - by) / rate;
    return tc > t0 && tc < t1 && at(tc) <= 0;
  }

  int w_, h_;
  const float* z_;
  std::vector<float> highest_;
};

}  // namespace

std::vector<float> ambientOcclusion(const OcclusionInput& in) {
  if (in.width < 1 || in.height < 1 || in.rays < 1)
    throw std::invalid_argument("ambientOcclusion: a size and a ray count of at least 1");
  if (in.tracer == OcclusionTracer::Horizon) return horizonOcclusion(in);
  const int w = in.width, h = in.height;
  const size_t texels = size_t(w) * size_t(h);
  const Field field(in);
  std::unique_ptr<RayScene> scene;
  if (in.tracer == OcclusionTracer::Embree) {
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
    scene = RayScene::fromHeightGrid(grid);
  }
  const auto occluded = [&](int x, int y, double z0, const double d[3], double tNear, double tFar) {
    if (!scene) return field.occluded(x, y, z0, d, tNear, tFar);
    Ray ray;
    ray.org[0] = float((x + 0.5) / w);
    ray.org[1] = float((y + 0.5) / h);
    ray.org[2] = float(z0);
    ray.dir[0] = float(d[0] / w);
    ray.dir[1] = float(d[1] / h);
    ray.dir[2] = float(d[2]);
    ray.tNear = float(tNear);
    ray.tFar = float(tFar);
    return scene->occluded(ray);
  };
  // No ray climbing above the field's highest vertex can meet it: each ray ends there.
  const double top = *std::max_element(in.heights, in.heights + texels);
  std::vector<float> out(texels);
  std::atomic<bool> stop{false};
  std::atomic<int> rowsDone{0};
  const double eps = 1e-4 * std::min(1.0 / w, 1.0 / h);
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
      const double z0 = double(in.heights[t]) + eps;
      uint64_t state = scratch::splitMix64(in.seed ^ scratch::splitMix64(t));
      int open = 0;
      for (int k = 0; k < in.rays; ++k) {
        // Cosine-weighted: the unit disk's point at radius sqrt(u), u stratified in the ray
        // index's share of [0, 1), its azimuth's cosine and sine those of a point drawn
        // uniformly in the disk (rejection: no trigonometry), lifted onto the hemisphere.
        const double u = (k + uniform(state)) / in.rays;
        double c, s, q;
        do {
          c = 2 * uniform(state) - 1;
          s = 2 * uniform(state) - 1;
          q = c * c + s * s;
        } while (q > 1 || q < 1e-12);
        const double r = std::sqrt(u / q), lx = r * c, ly = r * s, lz = std::sqrt(1 - u);
        double d[3];
        for (int m = 0; m < 3; ++m) d[m] = lx * tx[m] + ly * ty[m] + lz * n[m];
        double tFar = in.reach;
        if (d[2] > 0) tFar = std::min(tFar, (top - z0) / d[2]);
        // Across in texels, the row running along -v; up in tile units.
        const double g[3] = {d[0] * w, -d[1] * h, d[2]};
        open += tFar <= eps || !occluded(x, y, z0, g, eps, tFar);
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
