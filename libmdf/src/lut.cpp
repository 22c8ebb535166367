#include "mdf/lut.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "mdf/batch.h"
#include "mdf/disk.h"

namespace mdf {

namespace detail {

// Sizes `pixels` to n zeroed floats. A 64 MiB table is 16 384 pages of 4 KiB, each
// faulted on first touch by the zero-fill that resize() does on the calling thread
// (docs/benchmarks.md, "LUT bake", for what it costs). On Linux the capacity is reserved
// first and marked for transparent huge pages (a hint, no I/O, and nothing but the speed
// depends on it), so the same fill faults 2 MiB at a time. Elsewhere, or where THP is
// off, it is a plain resize().
void resizeZeroed(std::vector<float>& pixels, size_t n) {
  pixels.clear();
  pixels.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20, kPage = 4096;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(pixels.data());
  const uintptr_t end = begin + n * sizeof(float);
  const uintptr_t first = (begin + kPage - 1) & ~(kPage - 1);
  if (n * sizeof(float) >= 2 * kHuge && end > first)
    madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);  // a hint: errors ignored
#endif
  pixels.resize(n);
}

}  // namespace detail

namespace {

// Centre of cell k of n, mapped to [-1, 1]; `flip` for rows (row 0 at the top = +1).
double cellCentre(int k, int n, bool flip) {
  const double s = 2.0 * (k + 0.5) / n - 1.0;
  return flip ? -s : s;
}

}  // namespace

Vec2<double> lutDelta(const LutLayout& layout, int i, int j) {
  return concentric(cellCentre(i, layout.deltaRes, false), cellCentre(j, layout.deltaRes, true));
}

Vec2<double> lutPoint(const LutLayout& layout, int a, int b) {
  return concentric(cellCentre(a, layout.hRes, false), cellCentre(b, layout.hRes, true));
}

LutImage tabulate(LutContent content, Variant v, Lobe<double> lobe, const LutLayout& layout,
                  const TabulateOptions& options) {
  const int M = layout.deltaRes, N = layout.hRes;
  LutImage out{layout, content, LutLayout::channels(content), {}};
  detail::resizeZeroed(out.pixels, size_t(layout.texels()) * out.channels);

  // The N² disk points and their unit vectors are shared by every tile. A row of a tile
  // is one call of deformedMdfBatch (batch.h) on the unit vectors, with the tile's tilt.
  std::vector<Vec2<double>> points(size_t(N) * N);
  std::vector<Vec3<double>> dirs(size_t(N) * N);
  for (int b = 0; b < N; ++b)
    for (int a = 0; a < N; ++a) {
      points[size_t(b) * N + a] = lutPoint(layout, a, b);
      dirs[size_t(b) * N + a] = diskToHemisphere(points[size_t(b) * N + a]);
    }

  std::atomic<int64_t> tilesDone{0};
  std::atomic<bool> cancelled{false};
  const int64_t tiles = int64_t(M) * M;
  const int64_t side = layout.side();

  auto bakeTiles = [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<double> values(content == LutContent::Mdf ? N : 0);  // one row
    for (int64_t tile = r.begin(); tile != r.end(); ++tile) {
      if (cancelled.load(std::memory_order_relaxed)) return;
      const int i = int(tile % M), j = int(tile / M);
      const Tilt<double> tilt = Tilt<double>::fromDelta(lutDelta(layout, i, j));
      for (int b = 0; b < N; ++b) {
        float* row = out.pixels.data() +
                     size_t(((int64_t(j) * N + b) * side + int64_t(i) * N) * out.channels);
        if (content == LutContent::Mdf) {
          deformedMdfBatch(v, lobe, {&tilt, 1}, {dirs.data() + size_t(b) * N, size_t(N)}, values);
          for (int a = 0; a < N; ++a) row[a] = float(values[a]);
        } else {
          const Vec2<double>* q = points.data() + size_t(b) * N;
          for (int a = 0; a < N; ++a) {
            const RadialPreimage<double> pre = inverseRadialWarp(q[a], tilt);
            row[3 * a + 0] = float(pre.p.x);
            row[3 * a + 1] = float(pre.p.y);
            row[3 * a + 2] = float(radialJacobianFactor(pre));
          }
        }
      }
      const int64_t done = tilesDone.fetch_add(1, std::memory_order_relaxed) + 1;
      if (options.progress && !options.progress(double(done) / double(tiles)))
        cancelled.store(true, std::memory_order_relaxed);
    }
  };
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, tiles), bakeTiles);
  if (cancelled.load()) out.pixels.clear();
  return out;
}

namespace {

// Bilinear lookup inside tile (i, j) at continuous texel coordinates (fx, fy), texel
// centres at k + 0.5, clamped to the tile's centres as a shader's half-texel inset does.
float tileBilinear(const LutImage& lut, int i, int j, double fx, double fy, int channel) {
  const int N = lut.layout.hRes;
  const double x = std::clamp(fx - 0.5, 0.0, double(N - 1));
  const double y = std::clamp(fy - 0.5, 0.0, double(N - 1));
  const int x0 = std::min(int(x), N - 1), y0 = std::min(int(y), N - 1);
  const int x1 = std::min(x0 + 1, N - 1), y1 = std::min(y0 + 1, N - 1);
  const double wx = x - x0, wy = y - y0;
  const int64_t ox = int64_t(i) * N, oy = int64_t(j) * N;
  const double v00 = lut.at(ox + x0, oy + y0, channel), v10 = lut.at(ox + x1, oy + y0, channel);
  const double v01 = lut.at(ox + x0, oy + y1, channel), v11 = lut.at(ox + x1, oy + y1, channel);
  return float((v00 * (1 - wx) + v10 * wx) * (1 - wy) + (v01 * (1 - wx) + v11 * wx) * wy);
}

}  // namespace

float lookupLut(const LutImage& lut, Vec2<double> q, Vec2<double> delta, int channel) {
  const int M = lut.layout.deltaRes, N = lut.layout.hRes;
  // Continuous coordinates: square [-1, 1]² → [0, res], rows flipped (row 0 at the top).
  const Vec2<double> sq = inverseConcentric(q);
  const double fx = (sq.x + 1) * 0.5 * N, fy = (1 - sq.y) * 0.5 * N;
  const Vec2<double> sd = inverseConcentric(delta);
  const double dx = std::clamp((sd.x + 1) * 0.5 * M - 0.5, 0.0, double(M - 1));
  const double dy = std::clamp((1 - sd.y) * 0.5 * M - 0.5, 0.0, double(M - 1));
  const int i0 = std::min(int(dx), M - 1), j0 = std::min(int(dy), M - 1);
  const int i1 = std::min(i0 + 1, M - 1), j1 = std::min(j0 + 1, M - 1);
  const double wx = dx - i0, wy = dy - j0;
  const double a = tileBilinear(lut, i0, j0, fx, fy, channel);
  const double b = tileBilinear(lut, i1, j0, fx, fy, channel);
  const double c = tileBilinear(lut, i0, j1, fx, fy, channel);
  const double d = tileBilinear(lut, i1, j1, fx, fy, channel);
  return float((a * (1 - wx) + b * wx) * (1 - wy) + (c * (1 - wx) + d * wx) * wy);
}

}  // namespace mdf
