// Rasterisation of the pit field (MATH.md section 7) into texel maps with stratified
// sub-samples; slope moments after Olano and Baker, "LEAN mapping", I3D 2010.
//
// Per tile of about 64×64 sub-samples: a depth pass (each pit whose footprint meets the
// tile keeps, per sub-sample, the deepest H² = (d r)²(1 - |q|²)), then a shading pass
// (the winner's analytic normal, height and slope), then the average per texel. Both
// passes walk each pit's footprint row by row over the exact extent of the ellipse, so
// the work follows the area the pits cover.
#include "scratch/raster.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace scratch {

namespace {

// SplitMix64's finaliser: the per-texel jitter seed.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// mask ? a : b with mask all ones or all zeros, bitwise: GCC 12 turns several `?:` on
// one condition into a branch, which stops it vectorising the loop; this it vectorises.
inline float select(uint32_t mask, float a, float b) {
  return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & mask) | (std::bit_cast<uint32_t>(b) & ~mask));
}

constexpr int kTileSamples = 64;  // sub-samples per tile side (about)

struct Entry {
  uint32_t pit;
  int8_t kx, ky;  // the periodic copy: centre + (kx, ky)
};

// A pit's copy in a tile's local sub-sample coordinates (x right, y down, in
// sub-samples, origin at the tile's first sub-sample).
struct TilePit {
  float cx, cy;                  // centre
  float a11, a12, a21, a22;      // q = A · (x - cx, y - cy)
  float k;                       // (d r / maxDepth)²: H² in the depth test
  float g11, g12, g21, g22;      // G = Γ · q (MATH.md: normal = normalize(-G, z))
  float dr;                      // d·r: H = -d r z
  double qa, qb, qc, det;        // |q|² = qa dx² + 2 qb dx dy + qc dy², det = qa qc - qb²
  int row0, row1;                // the rows of the tile it may touch
};

struct Buffers {
  std::vector<float> xs, ys, best, nx, ny, nz, h, sx, sy;
  std::vector<int32_t> who;
  std::vector<TilePit> pits;
  std::vector<std::pair<uint32_t, int>> votes;
  void resize(size_t n, bool moments) {
    for (auto* v : {&xs, &ys, &best, &nx, &ny, &nz, &h}) v->resize(n);
    if (moments) {
      sx.resize(n);
      sy.resize(n);
    }
    who.resize(n);
  }
};

struct Geometry {
  int width, height, n;      // texels, sub-samples per texel side
  int tileTexels;            // texels per tile side
  int tilesX, tilesY;
  int64_t samplesX, samplesY;  // sub-samples across the whole map
};

// Columns [c0, c1] of row `row` (local y in [row, row + 1)) that the ellipse may touch:
// the exact extent of the ellipse over the strip, padded a little (the float test in
// the passes is the authority; this range only has to contain what it accepts).
bool rowSpan(const TilePit& p, int row, int width, int& c0, int& c1) {
  const double yExt = std::sqrt(p.qa / p.det), xExt = std::sqrt(p.qc / p.det);
  const double y0 = std::max(double(row) - p.cy, -yExt), y1 = std::min(double(row) + 1 - p.cy, yExt);
  if (y0 > y1) return false;
  auto halfChord = [&](double dy) { return std::sqrt(std::max(0.0, p.qa - p.det * dy * dy)); };
  // Right end (-b y + sqrt(a - det y²))/a is concave in y: its maximum is x_ext at
  // y = -b x_ext / c when that lies in the strip; the left end mirrors it.
  const double yRight = -p.qb * xExt / p.qc, yLeft = -yRight;
  double right, left;
  if (yRight >= y0 && yRight <= y1)
    right = xExt;
  else
    right = std::max((-p.qb * y0 + halfChord(y0)) / p.qa, (-p.qb * y1 + halfChord(y1)) / p.qa);
  if (yLeft >= y0 && yLeft <= y1)
    left = -xExt;
  else
    left = std::min((-p.qb * y0 - halfChord(y0)) / p.qa, (-p.qb * y1 - halfChord(y1)) / p.qa);
  constexpr double kPad = 0.01;
  const double lo = std::floor(double(p.cx) + left - kPad), hi = std::floor(double(p.cx) + right + kPad);
  if (hi < 0 || lo > double(width - 1)) return false;
  c0 = int(std::max(lo, 0.0));
  c1 = int(std::min(hi, double(width - 1)));
  return c0 <= c1;
}

// The passes over one row of a tile, columns [c0, c1]. Separate functions with restrict
// parameters: GCC 12 vectorises them (4 floats at a time with SSE2); inside the tile
// loop, with local restrict pointers, it does not.
void depthRow(const TilePit& p, int32_t id, int c0, int c1, const float* __restrict xs,
              const float* __restrict ys, float* __restrict best, int32_t* __restrict who) {
  const float cx = p.cx, cy = p.cy, a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22, k = p.k;
  for (int c = c0; c <= c1; ++c) {
    const float dx = xs[c] - cx, dy = ys[c] - cy;
    const float qx = a11 * dx + a12 * dy, qy = a21 * dx + a22 * dy;
    const float t = 1.0f - qx * qx - qy * qy;
    const float v = k * t;
    const bool wins = (t > 0.0f) & (v > best[c]);
    best[c] = wins ? v : best[c];
    who[c] = wins ? id : who[c];
  }
}

void shadeRow(const TilePit& p, int32_t id, int c0, int c1, const int32_t* __restrict who,
              const float* __restrict xs, const float* __restrict ys, float* __restrict nx,
              float* __restrict ny, float* __restrict nz, float* __restrict hh) {
  const float cx = p.cx, cy = p.cy, a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22;
  const float g11 = p.g11, g12 = p.g12, g21 = p.g21, g22 = p.g22, dr = p.dr;
  for (int c = c0; c <= c1; ++c) {
    const float dx = xs[c] - cx, dy = ys[c] - cy;
    const float qx = a11 * dx + a12 * dy, qy = a21 * dx + a22 * dy;
    const float t = 1.0f - qx * qx - qy * qy;
    const float z = std::sqrt(t > 0.0f ? t : 0.0f);
    const float gx = g11 * qx + g12 * qy, gy = g21 * qx + g22 * qy;
    // Scaled first by the sum of the magnitudes (between 1 and 3 times the largest
    // component): no underflow for a tiny depth ratio. A sum, not a max: GCC 12 does not
    // vectorise chains of selects.
    const float inv = 1.0f / (std::abs(gx) + std::abs(gy) + z + 1e-30f);
    const float ux = gx * inv, uy = gy * inv, uz = z * inv;
    const float l = 1.0f / std::sqrt(ux * ux + uy * uy + uz * uz);
    const uint32_t mine = uint32_t(-int32_t(who[c] == id));
    nx[c] = select(mine, -ux * l, nx[c]);
    ny[c] = select(mine, -uy * l, ny[c]);
    nz[c] = select(mine, uz * l, nz[c]);
    hh[c] = select(mine, -dr * z, hh[c]);
  }
}

void slopeRow(const TilePit& p, int32_t id, float maxSlope, int c0, int c1,
              const int32_t* __restrict who, const float* __restrict xs, const float* __restrict ys,
              float* __restrict sx, float* __restrict sy) {
  const float cx = p.cx, cy = p.cy, a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22;
  const float g11 = p.g11, g12 = p.g12, g21 = p.g21, g22 = p.g22;
  for (int c = c0; c <= c1; ++c) {
    const float dx = xs[c] - cx, dy = ys[c] - cy;
    const float qx = a11 * dx + a12 * dy, qy = a21 * dx + a22 * dy;
    const float t = 1.0f - qx * qx - qy * qy;
    const float z = std::sqrt(t > 0.0f ? t : 0.0f);
    const float gx = g11 * qx + g12 * qy, gy = g21 * qx + g22 * qy;
    const float g = std::sqrt(gx * gx + gy * gy);
    // -G/z, limited to length maxSlope (the rim's slope is infinite).
    const uint32_t clamp = uint32_t(-int32_t(g > maxSlope * z));
    const float scale = select(clamp, maxSlope / (g + 1e-30f), 1.0f / (z + 1e-30f));
    const uint32_t mine = uint32_t(-int32_t(who[c] == id));
    sx[c] = select(mine, -gx * scale, sx[c]);
    sy[c] = select(mine, -gy * scale, sy[c]);
  }
}

class Rasterizer {
 public:
  Rasterizer(const PitField& field, const RasterOptions& o) : field_(field), o_(o) {
    g_.width = o.width;
    g_.height = o.height;
    g_.n = o.samples;
    g_.tileTexels = std::max(1, kTileSamples / o.samples);
    g_.tilesX = (o.width + g_.tileTexels - 1) / g_.tileTexels;
    g_.tilesY = (o.height + g_.tileTexels - 1) / g_.tileTexels;
    g_.samplesX = int64_t(o.width) * o.samples;
    g_.samplesY = int64_t(o.height) * o.samples;
    const double md = field.maxDepth();
    invMaxDepth_ = md > 0 ? 1 / md : 1;
  }

  RasterMaps run() {
    RasterMaps maps;
    maps.width = o_.width;
    maps.rows = o_.height;
    const size_t texels = size_t(o_.width) * size_t(o_.height);
    maps.normal.assign(texels * 3, 0.0f);
    if (o_.wantHeight) maps.height.assign(texels, 0.0f);
    if (o_.wantIds) maps.ids.assign(texels, 0u);
    if (o_.wantCoverage) maps.coverage.assign(texels, 0.0f);
    if (o_.wantMoments) maps.moments.assign(texels * 5, 0.0f);
    bin();

    const size_t tiles = size_t(g_.tilesX) * size_t(g_.tilesY);
    const size_t side = size_t(g_.tileTexels) * size_t(g_.n);
    tbb::enumerable_thread_specific<Buffers> buffers([&] {
      Buffers b;
      b.resize(side * side, o_.wantMoments);
      return b;
    });
    std::atomic<size_t> done{0};
    std::atomic<bool> cancel{false};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles), [&](const tbb::blocked_range<size_t>& r) {
      Buffers& b = buffers.local();
      for (size_t t = r.begin(); t != r.end(); ++t) {
        if (cancel.load(std::memory_order_relaxed)) return;
        tile(int(t % size_t(g_.tilesX)), int(t / size_t(g_.tilesX)), tileStart_[t], tileStart_[t + 1], b, maps);
        const size_t d = done.fetch_add(1) + 1;
        if (o_.progress && !o_.progress(double(d) / double(tiles))) cancel = true;
      }
    });
    if (cancel) {
      maps = RasterMaps{};
      maps.cancelled = true;
    }
    return maps;
  }

 private:
  // Every periodic copy of every pit whose bounding box meets the map, listed in the
  // tiles its box meets, in increasing pit order (the depth test keeps the first of
  // equals: the lower index wins ties).
  void bin() {
    const auto& shapes = field_.shapes();
    const int64_t tileSamples = int64_t(g_.tileTexels) * g_.n;
    std::vector<uint32_t> counts(size_t(g_.tilesX) * size_t(g_.tilesY) + 1, 0);
    auto forEach = [&](auto&& visit) {
      for (size_t i = 0; i < shapes.size(); ++i) {
        const PitShape& s = shapes[i];
        const double ex = s.halfExtent.x * double(g_.samplesX), ey = s.halfExtent.y * double(g_.samplesY);
        for (int ky = -1; ky <= 1; ++ky) {
          const double cy = (1 - (s.centre.y + ky)) * double(g_.samplesY);
          const double r0 = std::floor(cy - ey), r1 = std::floor(cy + ey);
          if (r1 < 0 || r0 > double(g_.samplesY - 1)) continue;
          const int ty0 = int(int64_t(std::max(r0, 0.0)) / tileSamples);
          const int ty1 = int(int64_t(std::min(r1, double(g_.samplesY - 1))) / tileSamples);
          for (int kx = -1; kx <= 1; ++kx) {
            const double cx = (s.centre.x + kx) * double(g_.samplesX);
            const double c0 = std::floor(cx - ex), c1 = std::floor(cx + ex);
            if (c1 < 0 || c0 > double(g_.samplesX - 1)) continue;
            const int tx0 = int(int64_t(std::max(c0, 0.0)) / tileSamples);
            const int tx1 = int(int64_t(std::min(c1, double(g_.samplesX - 1))) / tileSamples);
            for (int ty = ty0; ty <= ty1; ++ty)
              for (int tx = tx0; tx <= tx1; ++tx)
                visit(size_t(ty) * size_t(g_.tilesX) + size_t(tx), Entry{uint32_t(i), int8_t(kx), int8_t(ky)});
          }
        }
      }
    };
    forEach([&](size_t t, const Entry&) { ++counts[t + 1]; });
    tileStart_.assign(counts.size(), 0);
    for (size_t t = 1; t < counts.size(); ++t) tileStart_[t] = tileStart_[t - 1] + counts[t];
    entries_.resize(tileStart_.back());
    std::vector<size_t> fill(tileStart_.begin(), tileStart_.end() - 1);
    forEach([&](size_t t, const Entry& e) { entries_[fill[t]++] = e; });
  }

  TilePit prepare(const Entry& e, int64_t sx0, int64_t sy0, int rows) const {
    const PitShape& s = field_.shapes()[e.pit];
    const double wn = double(g_.samplesX), hn = double(g_.samplesY);
    TilePit p;
    // Centre in local sub-sample coordinates: x = u·W·N - sx0, y = (1 - v)·H·N - sy0.
    p.cx = float((s.centre.x + e.kx) * wn - double(sx0));
    p.cy = float((1 - (s.centre.y + e.ky)) * hn - double(sy0));
    // w = ((x - cx)/(W N), -(y - cy)/(H N)); q = diag(1/(s r), 1/r) Rot(-θ) w.
    const double a11 = s.cosA * s.invLong / wn, a12 = -s.sinA * s.invLong / hn;
    const double a21 = -s.sinA * s.invCross / wn, a22 = -s.cosA * s.invCross / hn;
    p.a11 = float(a11);
    p.a12 = float(a12);
    p.a21 = float(a21);
    p.a22 = float(a22);
    p.qa = a11 * a11 + a21 * a21;
    p.qb = a11 * a12 + a21 * a22;
    p.qc = a12 * a12 + a22 * a22;
    p.det = (a11 * a22 - a12 * a21) * (a11 * a22 - a12 * a21);
    const double dr = s.depth * s.radius;
    p.k = float((dr * invMaxDepth_) * (dr * invMaxDepth_));
    p.dr = float(dr);
    // G = d r Mᵀ q (see samplePit).
    p.g11 = float(s.depth * s.cosA / s.stretch);
    p.g12 = float(-s.depth * s.sinA);
    p.g21 = float(s.depth * s.sinA / s.stretch);
    p.g22 = float(s.depth * s.cosA);
    const double yExt = std::sqrt(p.qa / p.det);
    p.row0 = int(std::max(0.0, std::floor(double(p.cy) - yExt - 0.01)));
    p.row1 = int(std::min(double(rows - 1), std::floor(double(p.cy) + yExt + 0.01)));
    return p;
  }

  void tile(int tx, int ty, size_t e0, size_t e1, Buffers& b, RasterMaps& maps) const {
    const int n = g_.n, tt = g_.tileTexels;
    const int i0 = tx * tt, j0 = ty * tt;
    const int tw = std::min(tt, g_.width - i0), th = std::min(tt, g_.height - j0);
    const int cols = tw * n, rows = th * n;
    const int stride = tt * n;
    const int64_t sx0 = int64_t(i0) * n, sy0 = int64_t(j0) * n;

    // Sub-sample positions: stratum corner plus jitter (16-bit fractions, exact in float).
    for (int j = 0; j < th; ++j)
      for (int i = 0; i < tw; ++i) {
        uint64_t state = mix64(o_.seed ^ mix64((uint64_t(uint32_t(j0 + j)) << 32) | uint32_t(i0 + i)));
        for (int bb = 0; bb < n; ++bb)
          for (int a = 0; a < n; ++a) {
            const size_t k = size_t((j * n + bb) * stride + i * n + a);
            float fx = 0.5f, fy = 0.5f;
            if (!o_.centred) {
              state = state * 6364136223846793005ull + 1442695040888963407ull;  // Knuth's MMIX LCG
              fx = (float(state >> 48) + 0.5f) * 0x1.0p-16f;
              fy = (float((state >> 32) & 0xffff) + 0.5f) * 0x1.0p-16f;
            }
            b.xs[k] = float(i * n + a) + fx;
            b.ys[k] = float(j * n + bb) + fy;
          }
      }
    for (int y = 0; y < rows; ++y) {
      const size_t k0 = size_t(y * stride), k1 = k0 + size_t(cols);
      std::fill(b.best.begin() + k0, b.best.begin() + k1, -1.0f);
      std::fill(b.who.begin() + k0, b.who.begin() + k1, -1);
      std::fill(b.nx.begin() + k0, b.nx.begin() + k1, 0.0f);
      std::fill(b.ny.begin() + k0, b.ny.begin() + k1, 0.0f);
      std::fill(b.nz.begin() + k0, b.nz.begin() + k1, 1.0f);
      std::fill(b.h.begin() + k0, b.h.begin() + k1, 0.0f);
      if (o_.wantMoments) {
        std::fill(b.sx.begin() + k0, b.sx.begin() + k1, 0.0f);
        std::fill(b.sy.begin() + k0, b.sy.begin() + k1, 0.0f);
      }
    }

    b.pits.clear();
    for (size_t e = e0; e < e1; ++e) b.pits.push_back(prepare(entries_[e], sx0, sy0, rows));

    // Depth pass: keep the deepest pit per sub-sample (H² largest; strict: ties keep the
    // earlier, lower-index pit).
    for (size_t e = 0; e < b.pits.size(); ++e) {
      const TilePit& p = b.pits[e];
      for (int y = p.row0; y <= p.row1; ++y) {
        int c0, c1;
        if (!rowSpan(p, y, cols, c0, c1)) continue;
        const size_t off = size_t(y * stride);
        depthRow(p, int32_t(e), c0, c1, b.xs.data() + off, b.ys.data() + off, b.best.data() + off,
                 b.who.data() + off);
      }
    }

    // Shading pass: the winner's analytic normal, height and slope.
    for (size_t e = 0; e < b.pits.size(); ++e) {
      const TilePit& p = b.pits[e];
      for (int y = p.row0; y <= p.row1; ++y) {
        int c0, c1;
        if (!rowSpan(p, y, cols, c0, c1)) continue;
        const size_t off = size_t(y * stride);
        shadeRow(p, int32_t(e), c0, c1, b.who.data() + off, b.xs.data() + off, b.ys.data() + off,
                 b.nx.data() + off, b.ny.data() + off, b.nz.data() + off, b.h.data() + off);
        if (o_.wantMoments)
          slopeRow(p, int32_t(e), float(o_.maxSlope), c0, c1, b.who.data() + off, b.xs.data() + off,
                   b.ys.data() + off, b.sx.data() + off, b.sy.data() + off);
      }
    }

    // Texel averages, sub-samples in a fixed order.
    const double inv = 1.0 / double(n * n);
    for (int j = 0; j < th; ++j)
      for (int i = 0; i < tw; ++i) {
        double sn[3] = {0, 0, 0}, sh = 0, sm[5] = {0, 0, 0, 0, 0};
        int carved = 0;
        b.votes.clear();
        for (int bb = 0; bb < n; ++bb) {
          const size_t k0 = size_t((j * n + bb) * stride + i * n);
          for (int a = 0; a < n; ++a) {
            const size_t k = k0 + size_t(a);
            sn[0] += b.nx[k];
            sn[1] += b.ny[k];
            sn[2] += b.nz[k];
            sh += b.h[k];
            if (o_.wantMoments) {
              const double x = b.sx[k], y = b.sy[k];
              sm[0] += x;
              sm[1] += y;
              sm[2] += x * x;
              sm[3] += y * y;
              sm[4] += x * y;
            }
            if (b.who[k] >= 0) {
              ++carved;
              if (o_.wantIds) {
                const uint32_t pit = entries_[e0 + size_t(b.who[k])].pit;
                auto it = std::find_if(b.votes.begin(), b.votes.end(), [&](const auto& v) { return v.first == pit; });
                if (it == b.votes.end())
                  b.votes.emplace_back(pit, 1);
                else
                  ++it->second;
              }
            }
          }
        }
        const size_t t = size_t(j0 + j) * size_t(g_.width) + size_t(i0 + i);
        if (carved == 0) {  // exactly flat: no rounding of sums of (0, 0, 1)
          maps.normal[3 * t + 2] = 1.0f;
          continue;
        }
        for (int c = 0; c < 3; ++c) maps.normal[3 * t + size_t(c)] = float(sn[c] * inv);
        if (o_.wantHeight) maps.height[t] = float(sh * inv);
        if (o_.wantCoverage) maps.coverage[t] = float(double(carved) * inv);
        if (o_.wantMoments)
          for (int c = 0; c < 5; ++c) maps.moments[5 * t + size_t(c)] = float(sm[c] * inv);
        if (o_.wantIds) {
          std::pair<uint32_t, int> best{0, 0};
          for (const auto& v : b.votes)
            if (v.second > best.second || (v.second == best.second && v.first < best.first)) best = v;
          maps.ids[t] = best.first + 1;
        }
      }
  }

  const PitField& field_;
  const RasterOptions& o_;
  Geometry g_{};
  double invMaxDepth_ = 1;
  std::vector<size_t> tileStart_;
  std::vector<Entry> entries_;
};

}  // namespace

RasterMaps rasterize(const PitField& field, const RasterOptions& options) {
  if (options.width < 1 || options.height < 1 || options.width > 65536 || options.height > 65536)
    throw std::invalid_argument("rasterize: the size must be in [1, 65536] a side");
  if (options.samples < 1 || options.samples > 16)
    throw std::invalid_argument("rasterize: samples must be in [1, 16] a side");
  if (!(options.maxSlope > 0)) throw std::invalid_argument("rasterize: maxSlope must be > 0");
  if (field.size() > size_t(UINT32_MAX)) throw std::invalid_argument("rasterize: too many pits");
  return Rasterizer(field, options).run();
}

}  // namespace scratch
