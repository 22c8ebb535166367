// The horizon estimator of ambient occlusion on a periodic height field (MATH.md section
// 10.9): per azimuth, parallel digital lines swept across the torus, each keeping the upper
// convex hull of the (distance, height) profile behind it (Timonen 2013, "Line-Sweep Ambient
// Obscurance"), so that every texel's horizon is found in amortised O(1); the cosine-weighted
// arc above it, about the texel's normal projected onto the slice, in closed form (GTAO,
// Jimenez et al. 2016, "Practical realtime strategies for accurate indirect occlusion").
#include "occlusion_horizon.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>

#include <emmintrin.h>
#include <sleef.h>

#include "scratch/hash.h"

namespace render {

namespace {

// Lines one task sweeps in lockstep: at each step their texels lie in neighbouring rows
// (or columns) of one column (or row), so that they share cache lines.
constexpr int kLockstep = 16;

// SLEEF's arctangent of four floats (3.5 ulp), its SSE2 build: the same bits on every
// x86-64 machine, whatever the dispatcher would pick.
void atan4(const float* x, float* y) {
  _mm_storeu_ps(y, Sleef_atanf4_u35sse2(_mm_loadu_ps(x)));
}

// One azimuth's lines (MATH.md 10.9): each steps one texel along the major axis (x, or
// the rows), the minor axis following by `slope` texels a step, rounded; line j passes
// through minor coordinate j at step 0. Step i of the walk is at major coordinate i
// (dir +1) or majorN - 1 - i (dir -1), wrapped; steps -warm .. -1 only fill the hull.
struct Sweep {
  bool alongX = true;
  int majorN = 0, minorN = 0, dir = 1, warm = 0;
  double slope = 0, step = 0;  // minor texels and tile units a step
  float invStep = 0;
  float ex = 0, ey = 0;  // the direction of the hull's points from the texel (u, v)

  Sweep(double phi, int w, int h, double reach) {
    const double c = std::cos(phi), s = std::sin(phi);
    // Texels a tile unit along d = (c, s): c w across, -s h down the rows (+v up).
    const double across = c * w, down = -s * h;
    alongX = std::abs(across) >= std::abs(down);
    const double major = alongX ? across : down, minor = alongX ? down : across;
    majorN = alongX ? w : h;
    minorN = alongX ? h : w;
    dir = major >= 0 ? 1 : -1;
    step = 1 / std::abs(major);
    invStep = float(std::abs(major));
    slope = minor * step;
    warm = int(std::ceil(reach / step));
    ex = float(-c);
    ey = float(-s);
  }
};

// The shares of kLockstep half-slices (MATH.md 10.9): each the cosine-weighted arc from the
// zenith to the horizon (tan of its elevation `rise`, at least 0: no sky below the macro
// surface) or to the normal's own horizon, whichever comes first, times the normal's
// projection onto the slice (a = n·e towards the hull's side, nz up):
//   c = (nz - a σ) / (2 (1 + σ²)) + a (π/2 - atan σ) / 2, or (nz + a (π/2 + atan(a / nz))) / 2.
void halfSlices(const float* a, const float* nz, const float* rise, float* share) {
  constexpr float quarter = std::numbers::pi_v<float> / 2;
  float x[kLockstep], angle[kLockstep];
  bool normalFirst[kLockstep];
  for (int l = 0; l < kLockstep; ++l) {
    normalFirst[l] = a[l] < -rise[l] * nz[l];
    x[l] = normalFirst[l] ? a[l] / nz[l] : rise[l];
  }
  for (int l = 0; l < kLockstep; l += 4) atan4(x + l, angle + l);
  for (int l = 0; l < kLockstep; ++l) {
    const float r = rise[l];
    share[l] = normalFirst[l]
                   ? 0.5f * (nz[l] + a[l] * std::max(0.0f, quarter + angle[l]))
                   : 0.5f * (nz[l] - a[l] * r) / (1 + r * r) + 0.5f * a[l] * (quarter - angle[l]);
  }
}

// The field with the sweep's major axis along its rows: the map as it is for the lines
// along x, its transpose for the lines down the rows, so that each line reads its texels
// in order along a row (the hardware's prefetch follows them).
struct Layout {
  // A texel packed in 8 bytes (the sweeps read every texel once an azimuth): its height and
  // its normal's u and v in units of 1/32767 (nz = sqrt(1 - nu² - nv²), z up).
  struct Texel {
    float z;
    int16_t nu, nv;
  };
  std::vector<Texel> texels;
  std::vector<float> sum;  // the half-slices' shares, added up
  size_t rowLength;        // texels a row: the minor axis's stride

  // The map (transpose false) or its transpose.
  Layout(const OcclusionInput& in, bool transpose)
      : texels(size_t(in.width) * size_t(in.height)),
        sum(texels.size(), 0.0f),
        rowLength(size_t(transpose ? in.height : in.width)) {
    const size_t w = size_t(in.width), h = size_t(in.height);
    tbb::parallel_for(size_t(0), h, [&](size_t y) {
      for (size_t x = 0; x < w; ++x) {
        const size_t t = y * w + x;
        const float* n = &in.normals[3 * t];
        texels[transpose ? x * h + y : t] = {in.heights[t], int16_t(std::lround(n[0] * 32767.0f)),
                                             int16_t(std::lround(n[1] * 32767.0f))};
      }
    });
  }
};

// A vertex of a line's hull: its step along the line and its height.
struct Vertex {
  float step, z;
};

// Sweeps lines [j0, j1) of one azimuth, adding each texel's half-slice share into in.sum;
// hulls: room for kLockstep lines of sw.warm + sw.majorN vertices.
void sweepLines(Layout& in, const Sweep& sw, int j0, int j1, Vertex* hulls) {
  const int cap = sw.warm + sw.majorN, lines = j1 - j0;
  int size[kLockstep] = {};
  size_t at[kLockstep];
  float rise[kLockstep] = {};
  for (int i = -sw.warm; i < sw.majorN; ++i) {
    const size_t major = size_t(wrap(sw.dir > 0 ? i : sw.majorN - 1 - i, sw.majorN));
    int minor = wrap(j0 + int(std::floor(i * sw.slope + 0.5)), sw.minorN);
    for (int l = 0; l < lines; ++l, ++minor) {
      if (minor == sw.minorN) minor = 0;
      at[l] = major + size_t(minor) * in.rowLength;
    }
    const float here = float(i);  // exact: |i| < 2^24
    for (int l = 0; l < lines; ++l) {
      const float z = in.texels[at[l]].z;
      Vertex* hull = hulls + size_t(l) * size_t(cap);
      int n = size[l];
      // Pop the newest vertex while the one before it rises higher as seen from here: it
      // lies under the segment from that one to this texel (the hull's tangent from here).
      while (n >= 2 && (hull[n - 2].z - z) * (here - hull[n - 1].step) >=
                           (hull[n - 1].z - z) * (here - hull[n - 2].step))
        --n;
      rise[l] = n > 0 ? std::max(0.0f, (hull[n - 1].z - z) / (here - hull[n - 1].step)) : 0.0f;
      hull[n] = {here, z};
      size[l] = n + 1;
    }
    if (i < 0) continue;
    float a[kLockstep] = {}, nz[kLockstep] = {}, share[kLockstep];
    for (int l = 0; l < lines; ++l) {
      const Layout::Texel& tx = in.texels[at[l]];
      const float nu = float(tx.nu) * (1 / 32767.0f), nv = float(tx.nv) * (1 / 32767.0f);
      a[l] = nu * sw.ex + nv * sw.ey;
      nz[l] = std::sqrt(std::max(0.0f, 1 - nu * nu - nv * nv));
      rise[l] *= sw.invStep;
    }
    halfSlices(a, nz, rise, share);
    for (int l = 0; l < lines; ++l) in.sum[at[l]] += share[l];
  }
}

}  // namespace

std::vector<float> horizonOcclusion(const OcclusionInput& in) {
  const int w = in.width, h = in.height, azimuths = in.rays;
  Layout across(in, false), down(in, true);
  tbb::enumerable_thread_specific<std::vector<Vertex>> scratchHulls;
  // The azimuths' common rotation, drawn from the seed.
  const double offset = double(scratch::splitMix64(in.seed) >> 11) * 0x1.0p-53;
  for (int k = 0; k < azimuths; ++k) {
    const Sweep sw(2 * std::numbers::pi * (k + offset) / azimuths, w, h, in.reach);
    Layout& layout = sw.alongX ? across : down;
    const int blocks = (sw.minorN + kLockstep - 1) / kLockstep;
    // Each texel lies on one line of the azimuth: the tasks write disjoint texels, and
    // every texel's sums run over the azimuths in order, for any thread count.
    // One block a task: a worker the machine has paused holds up the azimuth's end by one
    // block at most.
    tbb::parallel_for(
        tbb::blocked_range<int>(0, blocks, 1),
        [&](const tbb::blocked_range<int>& r) {
          std::vector<Vertex>& hulls = scratchHulls.local();
          hulls.resize(size_t(kLockstep) * size_t(sw.warm + sw.majorN));
          for (int b = r.begin(); b < r.end(); ++b)
            sweepLines(layout, sw, b * kLockstep, std::min(sw.minorN, (b + 1) * kLockstep),
                       hulls.data());
        },
        tbb::simple_partitioner());
    if (in.progress && !in.progress(double(k + 1) / azimuths)) return {};
  }
  // A = (1/π) ∫ over the half-slices' azimuths (2π) of their shares (MATH.md 10.9).
  const float scale = float(2.0 / azimuths);
  std::vector<float>& sum = across.sum;
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t t = size_t(y) * size_t(w) + size_t(x), u = size_t(x) * size_t(h) + size_t(y);
      sum[t] = std::clamp((sum[t] + down.sum[u]) * scale, 0.0f, 1.0f);
    }
  });
  return std::move(sum);
}

}  // namespace render
