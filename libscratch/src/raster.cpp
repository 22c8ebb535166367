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

#include "scratch/hash.h"

namespace scratch {

namespace {

// mask ? a : b with mask all ones or all zeros, bitwise: GCC 12 turns several `?:` on
// one condition into a branch, which stops it vectorising the loop; this it vectorises.
inline float select(uint32_t mask, float a, float b) {
  return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & mask) |
                              (std::bit_cast<uint32_t>(b) & ~mask));
}

constexpr int kTileSamples = 64;  // sub-samples per tile side (about)

struct Entry {
  uint32_t pit;
  int8_t kx, ky;  // the periodic copy: centre + (kx, ky)
};

// A pit's copy in a tile's local sub-sample coordinates (x right, y down, in
// sub-samples, origin at the tile's first sub-sample).
struct TilePit {
  float cx, cy;              // centre, rounded to float
  float cxLo, cyLo;          // what the rounding lost: x - cx - cxLo keeps the digits
  float a11, a12, a21, a22;  // q = A · (x - cx, y - cy)
  float k;                   // (d r / maxDepth)²: H² in the depth test
  float g11, g12, g21, g22;  // G = Γ · q (MATH.md: normal = normalize(-G, z))
  float dr;                  // d·r: H = -d r z
  int row0, row1;            // the rows of the tile it touches (row0 > row1: none)
  size_t span0;              // its first row's span in Buffers::spans
};

// Columns [c0, c1] of one row (c0 > c1: none).
struct Span {
  int32_t c0, c1;
};

struct Buffers {
  std::vector<float> best, nx, ny, nz, h, sx, sy;
  std::vector<int32_t> who;
  std::vector<TilePit> pits;
  std::vector<Span> spans;
  std::vector<double> chordL, chordR;
  std::vector<int> activeLo, activeHi;  // per texel row of the tile: sub-sample columns
  // Column sums of one texel row's sub-sample rows.
  std::vector<float> accNx, accNy, accNz, accH, accCarved, accSx, accSy, accSxx, accSyy, accSxy;
  std::vector<std::pair<uint32_t, int>> votes;
  void resize(size_t side, bool moments) {
    for (auto* v : {&best, &nx, &ny, &nz, &h}) v->resize(side * side);
    if (moments) {
      sx.resize(side * side);
      sy.resize(side * side);
    }
    who.resize(side * side);
    for (auto* v :
         {&accNx, &accNy, &accNz, &accH, &accCarved, &accSx, &accSy, &accSxx, &accSyy, &accSxy})
      v->resize(side);
  }
};

struct Geometry {
  int width, height, n;  // texels, sub-samples per texel side
  int tileTexels;        // texels per tile side
  int tilesX, tilesY;
  int64_t samplesX, samplesY;  // sub-samples across the whole map
};

// The rows and, per row (local y in [row, row + 1)), the columns that the ellipse
// |q|² = qa dx² + 2 qb dx dy + qc dy² < 1 (det = qa qc - qb²) around (cx, cy) may touch:
// its exact extent over each strip, padded a little (the float test in the passes is the
// authority; the spans only have to contain what it accepts). Appends to b.spans and
// sets p.row0, p.row1, p.span0.
void computeSpans(TilePit& p, double cx, double cy, double qa, double qb, double qc, double det,
                  int rows, int cols, Buffers& b) {
  constexpr double kPad = 0.01;
  const double yExt = std::sqrt(qa / det), xExt = std::sqrt(qc / det);
  p.row0 = int(std::max(0.0, std::floor(cy - yExt - kPad)));
  p.row1 = int(std::min(double(rows - 1), std::floor(cy + yExt + kPad)));
  p.span0 = b.spans.size();
  if (p.row0 > p.row1) return;
  // The chord's ends at each strip boundary y (clamped to the ellipse's rows):
  // (-qb dy ∓ sqrt(qa - det dy²)) / qa.
  const int nb = p.row1 - p.row0 + 2;
  b.chordL.resize(size_t(nb));
  b.chordR.resize(size_t(nb));
  for (int i = 0; i < nb; ++i) {
    const double dy = std::clamp(double(p.row0 + i) - cy, -yExt, yExt);
    const double half = std::sqrt(std::max(0.0, qa - det * dy * dy));
    b.chordL[size_t(i)] = (-qb * dy - half) / qa;
    b.chordR[size_t(i)] = (-qb * dy + half) / qa;
  }
  // The right end is concave in y, the left convex: over a strip their extremes are at
  // the boundaries unless the ellipse's rightmost (leftmost) point lies inside it.
  const double yRight = -qb * xExt / qc, yLeft = -yRight;
  for (int r = p.row0; r <= p.row1; ++r) {
    const size_t i = size_t(r - p.row0);
    const double y0 = double(r) - cy, y1 = y0 + 1;
    const double right =
        (yRight >= y0 && yRight <= y1) ? xExt : std::max(b.chordR[i], b.chordR[i + 1]);
    const double left =
        (yLeft >= y0 && yLeft <= y1) ? -xExt : std::min(b.chordL[i], b.chordL[i + 1]);
    const double lo = std::max(std::floor(cx + left - kPad), 0.0);
    const double hi = std::min(std::floor(cx + right + kPad), double(cols - 1));
    b.spans.push_back(lo <= hi ? Span{int32_t(lo), int32_t(hi)} : Span{1, 0});
  }
}

// The passes over one row of a tile, columns [c0, c1]. Separate functions with restrict
// parameters: GCC 12 vectorises them (4 floats at a time with SSE2); inside the tile
// loop, with local restrict pointers, it does not.
void depthRow(const TilePit& p, int32_t id, int c0, int c1, const float* __restrict xs,
              const float* __restrict ys, float* __restrict best, int32_t* __restrict who) {
  const float cx = p.cx, cy = p.cy, cxLo = p.cxLo, cyLo = p.cyLo;
  const float a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22, k = p.k;
  for (int c = c0; c <= c1; ++c) {
    // (x - cx) rounds to half an ulp of the difference, then the centre's lost digits.
    const float dx = (xs[c] - cx) - cxLo, dy = (ys[c] - cy) - cyLo;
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
  const float cx = p.cx, cy = p.cy, cxLo = p.cxLo, cyLo = p.cyLo;
  const float a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22;
  const float g11 = p.g11, g12 = p.g12, g21 = p.g21, g22 = p.g22, dr = p.dr;
  for (int c = c0; c <= c1; ++c) {
    const float dx = (xs[c] - cx) - cxLo, dy = (ys[c] - cy) - cyLo;
    const float qx = a11 * dx + a12 * dy, qy = a21 * dx + a22 * dy;
    const float t = 1.0f - qx * qx - qy * qy;
    const float zz = t > 0.0f ? t : 0.0f;  // z², used as is (GCC 12 vectorises z*z badly)
    const float z = std::sqrt(zz);
    const float gx = g11 * qx + g12 * qy, gy = g21 * qx + g22 * qy;
    // normalize(-G, z). The 1e-37 (lost in any sum above 1e-30) only guards the sum of
    // squares underflowing, which needs a depth ratio below 1e-19 and a sub-sample on the
    // rim: the normal is then short but finite.
    const float l = 1.0f / std::sqrt(gx * gx + gy * gy + zz + 1e-37f);
    const uint32_t mine = uint32_t(-int32_t(who[c] == id));
    nx[c] = select(mine, -gx * l, nx[c]);
    ny[c] = select(mine, -gy * l, ny[c]);
    nz[c] = select(mine, z * l, nz[c]);
    hh[c] = select(mine, -dr * z, hh[c]);
  }
}

void slopeRow(const TilePit& p, int32_t id, float maxSlope, int c0, int c1,
              const int32_t* __restrict who, const float* __restrict xs, const float* __restrict ys,
              float* __restrict sx, float* __restrict sy) {
  const float cx = p.cx, cy = p.cy, cxLo = p.cxLo, cyLo = p.cyLo;
  const float a11 = p.a11, a12 = p.a12, a21 = p.a21, a22 = p.a22;
  const float g11 = p.g11, g12 = p.g12, g21 = p.g21, g22 = p.g22;
  for (int c = c0; c <= c1; ++c) {
    const float dx = (xs[c] - cx) - cxLo, dy = (ys[c] - cy) - cyLo;
    const float qx = a11 * dx + a12 * dy, qy = a21 * dx + a22 * dy;
    const float t = 1.0f - qx * qx - qy * qy;
    // z² = max(t, 0) as a bitwise select: with `?:` GCC 12 sinks the sqrt below into
    // branches and gives up vectorising.
    const float zz = select(uint32_t(-int32_t(t > 0.0f)), t, 0.0f);
    const float gx = g11 * qx + g12 * qy, gy = g21 * qx + g22 * qy;
    // -G/z, limited to length maxSlope (the rim's slope is infinite): the scale is
    // min(1/z, maxSlope/|G|).
    const float scale =
        std::min(1.0f / std::sqrt(zz + 1e-37f), maxSlope / std::sqrt(gx * gx + gy * gy + 1e-37f));
    const uint32_t mine = uint32_t(-int32_t(who[c] == id));
    sx[c] = select(mine, -gx * scale, sx[c]);
    sy[c] = select(mine, -gy * scale, sy[c]);
  }
}

class Rasterizer {
 public:
  Rasterizer(const PitField& field, const RasterOptions& o)
      : field_(field), o_(o), buffers_([this] {
          Buffers b;
          b.resize(size_t(stride_), o_.wantMoments);
          return b;
        }) {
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
    stride_ = g_.tileTexels * g_.n;
    jitter();
    bin();
  }

  int bandRows() const { return g_.tileTexels; }

  // Texel rows [row0, row1) (row0 a multiple of bandRows(), row1 too or the height).
  RasterMaps rows(int row0, int row1) {
    if (row0 < 0 || row1 > g_.height || row0 >= row1 || row0 % g_.tileTexels != 0 ||
        (row1 % g_.tileTexels != 0 && row1 != g_.height))
      throw std::invalid_argument("rasterize: a band must start and end on a tile row");
    RasterMaps maps;
    maps.width = o_.width;
    maps.rows = row1 - row0;
    const size_t texels = size_t(o_.width) * size_t(maps.rows);
    maps.normal.assign(texels * 3, 0.0f);
    if (o_.wantHeight) maps.height.assign(texels, 0.0f);
    if (o_.wantIds) maps.ids.assign(texels, 0u);
    if (o_.wantCoverage) maps.coverage.assign(texels, 0.0f);
    if (o_.wantMoments) maps.moments.assign(texels * 5, 0.0f);

    const size_t total = size_t(g_.tilesX) * size_t(g_.tilesY);
    const size_t t0 = size_t(row0 / g_.tileTexels) * size_t(g_.tilesX);
    const size_t t1 = size_t((row1 + g_.tileTexels - 1) / g_.tileTexels) * size_t(g_.tilesX);
    std::atomic<bool> cancel{false};
    tbb::parallel_for(tbb::blocked_range<size_t>(t0, t1), [&](const tbb::blocked_range<size_t>& r) {
      Buffers& b = buffers_.local();
      for (size_t t = r.begin(); t != r.end(); ++t) {
        if (cancel.load(std::memory_order_relaxed)) return;
        tile(int(t % size_t(g_.tilesX)), int(t / size_t(g_.tilesX)), row0, tileStart_[t],
             tileStart_[t + 1], b, maps);
        const size_t d = done_.fetch_add(1) + 1;
        if (o_.progress && !o_.progress(double(d) / double(total))) cancel = true;
      }
    });
    if (cancel) {
      maps = RasterMaps{};
      maps.cancelled = true;
    }
    return maps;
  }

 private:
  // The sub-sample positions inside a tile, shared by every tile: stratum corner plus a
  // jitter from a hash of (seed, texel in the tile, stratum), 16-bit fractions (exact in
  // float). The jitter repeats from tile to tile (every 64 sub-samples), which a regular
  // grid, repeating every sub-sample, does far more.
  void jitter() {
    const int n = g_.n, tt = g_.tileTexels;
    xs_.resize(size_t(stride_) * size_t(stride_));
    ys_.resize(xs_.size());
    for (int j = 0; j < tt; ++j)
      for (int i = 0; i < tt; ++i) {
        uint64_t state =
            splitMix64(o_.seed ^ splitMix64((uint64_t(uint32_t(j)) << 32) | uint32_t(i)));
        for (int bb = 0; bb < n; ++bb)
          for (int a = 0; a < n; ++a) {
            const size_t k = size_t((j * n + bb) * stride_ + i * n + a);
            float fx = 0.5f, fy = 0.5f;
            if (!o_.centred) {
              state = state * 6364136223846793005ull + 1442695040888963407ull;  // Knuth's MMIX LCG
              fx = (float(state >> 48) + 0.5f) * 0x1.0p-16f;
              fy = (float((state >> 32) & 0xffff) + 0.5f) * 0x1.0p-16f;
            }
            xs_[k] = float(i * n + a) + fx;
            ys_[k] = float(j * n + bb) + fy;
          }
      }
  }

  // Every periodic copy of every pit whose bounding box meets the map, listed in the
  // tiles its box meets, in increasing pit order (the depth test keeps the first of
  // equals: the lower index wins ties).
  void bin() {
    const auto& shapes = field_.shapes();
    const int64_t tileSamples = stride_;
    std::vector<size_t> counts(size_t(g_.tilesX) * size_t(g_.tilesY) + 1, 0);
    auto forEach = [&](auto&& visit) {
      for (size_t i = 0; i < shapes.size(); ++i) {
        const PitShape& s = shapes[i];
        const double ex = s.halfExtent.x * double(g_.samplesX),
                     ey = s.halfExtent.y * double(g_.samplesY);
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
                visit(size_t(ty) * size_t(g_.tilesX) + size_t(tx),
                      Entry{uint32_t(i), int8_t(kx), int8_t(ky)});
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

  void prepare(const Entry& e, int64_t sx0, int64_t sy0, int rows, int cols, Buffers& b) const {
    const PitShape& s = field_.shapes()[e.pit];
    const double wn = double(g_.samplesX), hn = double(g_.samplesY);
    TilePit p;
    // Centre in local sub-sample coordinates: x = u·W·N - sx0, y = (1 - v)·H·N - sy0.
    const double cx = (s.centre.x + e.kx) * wn - double(sx0);
    const double cy = (1 - (s.centre.y + e.ky)) * hn - double(sy0);
    p.cx = float(cx);
    p.cy = float(cy);
    p.cxLo = float(cx - double(p.cx));
    p.cyLo = float(cy - double(p.cy));
    // w = ((x - cx)/(W N), -(y - cy)/(H N)); q = diag(1/(s r), 1/r) Rot(-θ) w.
    const double a11 = s.cosA * s.invLong / wn, a12 = -s.sinA * s.invLong / hn;
    const double a21 = -s.sinA * s.invCross / wn, a22 = -s.cosA * s.invCross / hn;
    p.a11 = float(a11);
    p.a12 = float(a12);
    p.a21 = float(a21);
    p.a22 = float(a22);
    const double dr = s.depth * s.radius;
    p.k = float((dr * invMaxDepth_) * (dr * invMaxDepth_));
    p.dr = float(dr);
    // G = d r Mᵀ q (see samplePit).
    p.g11 = float(s.depth * s.cosA / s.stretch);
    p.g12 = float(-s.depth * s.sinA);
    p.g21 = float(s.depth * s.sinA / s.stretch);
    p.g22 = float(s.depth * s.cosA);
    // det = qa qc - qb², computed as the squared determinant of A: no cancellation for
    // long thin ellipses (qa qc - qb² loses about 2 log10(stretch) digits).
    const double detA = a11 * a22 - a12 * a21;
    computeSpans(p, double(p.cx), double(p.cy), a11 * a11 + a21 * a21, a11 * a12 + a21 * a22,
                 a12 * a12 + a22 * a22, detA * detA, rows, cols, b);
    b.pits.push_back(p);
  }

  // Tile (tx, ty) into `maps`, whose first row is texel row `row0` of the map.
  void tile(int tx, int ty, int row0, size_t e0, size_t e1, Buffers& b, RasterMaps& maps) const {
    const int n = g_.n, tt = g_.tileTexels, stride = stride_;
    const int i0 = tx * tt, j0 = ty * tt;
    const int tw = std::min(tt, g_.width - i0), th = std::min(tt, g_.height - j0);
    const int cols = tw * n, rows = th * n;
    const int64_t sx0 = int64_t(i0) * n, sy0 = int64_t(j0) * n;
    const float* xs = xs_.data();
    const float* ys = ys_.data();

    b.pits.clear();
    b.spans.clear();
    for (size_t e = e0; e < e1; ++e) prepare(entries_[e], sx0, sy0, rows, cols, b);

    // The columns any pit may touch, per texel row, widened to whole texels: only there
    // are buffers initialised and texels averaged; the rest is flat.
    b.activeLo.assign(size_t(th), cols);
    b.activeHi.assign(size_t(th), -1);
    for (const TilePit& p : b.pits)
      for (int y = p.row0; y <= p.row1; ++y) {
        const Span sp = b.spans[p.span0 + size_t(y - p.row0)];
        if (sp.c0 > sp.c1) continue;
        const size_t j = size_t(y / n);
        b.activeLo[j] = std::min(b.activeLo[j], sp.c0 / n * n);
        b.activeHi[j] = std::max(b.activeHi[j], sp.c1 / n * n + n - 1);
      }
    for (int j = 0; j < th; ++j) {
      if (b.activeLo[size_t(j)] > b.activeHi[size_t(j)]) continue;
      for (int y = j * n; y < (j + 1) * n; ++y) {
        const size_t k0 = size_t(y * stride + b.activeLo[size_t(j)]),
                     k1 = size_t(y * stride + b.activeHi[size_t(j)] + 1);
        std::fill(b.best.data() + k0, b.best.data() + k1, -1.0f);
        std::fill(b.who.data() + k0, b.who.data() + k1, -1);
        std::fill(b.nx.data() + k0, b.nx.data() + k1, 0.0f);
        std::fill(b.ny.data() + k0, b.ny.data() + k1, 0.0f);
        std::fill(b.nz.data() + k0, b.nz.data() + k1, 1.0f);
        std::fill(b.h.data() + k0, b.h.data() + k1, 0.0f);
        if (o_.wantMoments) {
          std::fill(b.sx.data() + k0, b.sx.data() + k1, 0.0f);
          std::fill(b.sy.data() + k0, b.sy.data() + k1, 0.0f);
        }
      }
    }

    // Depth pass: keep the deepest pit per sub-sample (H² largest; strict: ties keep the
    // earlier, lower-index pit).
    for (size_t e = 0; e < b.pits.size(); ++e) {
      const TilePit& p = b.pits[e];
      for (int y = p.row0; y <= p.row1; ++y) {
        const Span sp = b.spans[p.span0 + size_t(y - p.row0)];
        if (sp.c0 > sp.c1) continue;
        const size_t off = size_t(y * stride);
        depthRow(p, int32_t(e), sp.c0, sp.c1, xs + off, ys + off, b.best.data() + off,
                 b.who.data() + off);
      }
    }

    // Shading pass: the winner's analytic normal, height and slope.
    for (size_t e = 0; e < b.pits.size(); ++e) {
      const TilePit& p = b.pits[e];
      for (int y = p.row0; y <= p.row1; ++y) {
        const Span sp = b.spans[p.span0 + size_t(y - p.row0)];
        if (sp.c0 > sp.c1) continue;
        const size_t off = size_t(y * stride);
        shadeRow(p, int32_t(e), sp.c0, sp.c1, b.who.data() + off, xs + off, ys + off,
                 b.nx.data() + off, b.ny.data() + off, b.nz.data() + off, b.h.data() + off);
        if (o_.wantMoments)
          slopeRow(p, int32_t(e), float(o_.maxSlope), sp.c0, sp.c1, b.who.data() + off, xs + off,
                   ys + off, b.sx.data() + off, b.sy.data() + off);
      }
    }

    // Texel averages: first the n sub-sample rows of a texel row summed column by
    // column, then n columns per texel; floats, in a fixed order.
    const float inv = 1.0f / float(n * n);
    for (int j = 0; j < th; ++j) {
      const int lo = b.activeLo[size_t(j)], hi = b.activeHi[size_t(j)];
      if (lo <= hi) sumRows(b, j * n, n, lo, hi, stride);
      for (int i = 0; i < tw; ++i) {
        if (i * n < lo || i * n > hi) {  // no pit near: flat
          maps.normal[3 * (size_t(j0 + j - row0) * size_t(g_.width) + size_t(i0 + i)) + 2] = 1.0f;
          continue;
        }
        const size_t c0 = size_t(i * n);
        auto texelSum = [&](const std::vector<float>& acc) {
          float s = 0;
          for (int a = 0; a < n; ++a) s += acc[c0 + size_t(a)];
          return s;
        };
        const size_t t = size_t(j0 + j - row0) * size_t(g_.width) + size_t(i0 + i);
        const float carved = texelSum(b.accCarved);
        if (carved == 0) {  // exactly flat: no rounding of sums of (0, 0, 1)
          maps.normal[3 * t + 2] = 1.0f;
          continue;
        }
        float* nt = &maps.normal[3 * t];
        nt[0] = texelSum(b.accNx) * inv;
        nt[1] = texelSum(b.accNy) * inv;
        nt[2] = texelSum(b.accNz) * inv;
        if (o_.normalLength == NormalLength::Unit) {
          // The mean of unit normals with z >= 0 is 0 only if every sub-sample lies on a
          // rim with opposite normals; such a texel is left as it is (section 10.4).
          const float l = std::sqrt(nt[0] * nt[0] + nt[1] * nt[1] + nt[2] * nt[2]);
          if (l > 1e-30f)
            for (int k = 0; k < 3; ++k) nt[k] /= l;
        }
        if (o_.wantHeight) maps.height[t] = texelSum(b.accH) * inv;
        if (o_.wantCoverage) maps.coverage[t] = carved * inv;
        if (o_.wantMoments) {
          float* m = maps.moments.data() + 5 * t;
          m[0] = texelSum(b.accSx) * inv;
          m[1] = texelSum(b.accSy) * inv;
          m[2] = texelSum(b.accSxx) * inv;
          m[3] = texelSum(b.accSyy) * inv;
          m[4] = texelSum(b.accSxy) * inv;
        }
        if (o_.wantIds) maps.ids[t] = vote(b, e0, j * n, int(c0), n, stride) + 1;
      }
    }
  }

  // Column sums over the sub-sample rows [y0, y0 + n) of the tile, columns [lo, hi].
  void sumRows(Buffers& b, int y0, int n, int lo, int hi, int stride) const {
    const size_t w = size_t(hi - lo + 1);
    auto sum = [&](std::vector<float>& acc, const std::vector<float>& src) {
      float* __restrict a = acc.data() + lo;
      const float* s0 = src.data() + size_t(y0 * stride + lo);
      std::copy(s0, s0 + w, a);
      for (int r = 1; r < n; ++r) {
        const float* __restrict s = src.data() + size_t((y0 + r) * stride + lo);
        for (size_t c = 0; c < w; ++c) a[c] += s[c];
      }
    };
    sum(b.accNx, b.nx);
    sum(b.accNy, b.ny);
    sum(b.accNz, b.nz);
    if (o_.wantHeight) sum(b.accH, b.h);
    {
      float* __restrict a = b.accCarved.data() + lo;
      std::fill(a, a + w, 0.0f);
      for (int r = 0; r < n; ++r) {
        const int32_t* __restrict who = b.who.data() + size_t((y0 + r) * stride + lo);
        for (size_t c = 0; c < w; ++c) a[c] += who[c] >= 0 ? 1.0f : 0.0f;
      }
    }
    if (o_.wantMoments) {
      sum(b.accSx, b.sx);
      sum(b.accSy, b.sy);
      float* __restrict xx = b.accSxx.data() + lo;
      float* __restrict yy = b.accSyy.data() + lo;
      float* __restrict xy = b.accSxy.data() + lo;
      std::fill(xx, xx + w, 0.0f);
      std::fill(yy, yy + w, 0.0f);
      std::fill(xy, xy + w, 0.0f);
      for (int r = 0; r < n; ++r) {
        const float* __restrict sx = b.sx.data() + size_t((y0 + r) * stride + lo);
        const float* __restrict sy = b.sy.data() + size_t((y0 + r) * stride + lo);
        for (size_t c = 0; c < w; ++c) {
          xx[c] += sx[c] * sx[c];
          yy[c] += sy[c] * sy[c];
          xy[c] += sx[c] * sy[c];
        }
      }
    }
  }

  // The pit that wins most of a texel's carved sub-samples (ties: the lower index).
  uint32_t vote(Buffers& b, size_t e0, int y0, int c0, int n, int stride) const {
    b.votes.clear();
    for (int r = 0; r < n; ++r)
      for (int a = 0; a < n; ++a) {
        const int32_t w = b.who[size_t((y0 + r) * stride + c0 + a)];
        if (w < 0) continue;
        const uint32_t pit = entries_[e0 + size_t(w)].pit;
        auto it = std::find_if(b.votes.begin(), b.votes.end(),
                               [&](const auto& v) { return v.first == pit; });
        if (it == b.votes.end())
          b.votes.emplace_back(pit, 1);
        else
          ++it->second;
      }
    std::pair<uint32_t, int> best{0, 0};
    for (const auto& v : b.votes)
      if (v.second > best.second || (v.second == best.second && v.first < best.first)) best = v;
    return best.first;
  }

  const PitField& field_;
  const RasterOptions o_;
  Geometry g_{};
  int stride_ = 64;
  tbb::enumerable_thread_specific<Buffers> buffers_;
  std::atomic<size_t> done_{0};
  double invMaxDepth_ = 1;
  std::vector<float> xs_, ys_;
  std::vector<size_t> tileStart_;
  std::vector<Entry> entries_;
};

void checkOptions(const PitField& field, const RasterOptions& options) {
  if (options.width < 1 || options.height < 1 || options.width > 65536 || options.height > 65536)
    throw std::invalid_argument("rasterize: the size must be in [1, 65536] a side");
  if (options.samples < 1 || options.samples > 16)
    throw std::invalid_argument("rasterize: samples must be in [1, 16] a side");
  if (!(options.maxSlope > 0)) throw std::invalid_argument("rasterize: maxSlope must be > 0");
  if (field.size() > size_t(UINT32_MAX)) throw std::invalid_argument("rasterize: too many pits");
}

}  // namespace

struct BandRasterizer::Impl : Rasterizer {
  using Rasterizer::Rasterizer;
};

BandRasterizer::BandRasterizer(const PitField& field, const RasterOptions& options) {
  checkOptions(field, options);
  impl_ = std::make_unique<Impl>(field, options);
}
BandRasterizer::~BandRasterizer() = default;
int BandRasterizer::bandRows() const {
  return impl_->bandRows();
}
RasterMaps BandRasterizer::rows(int row0, int row1) {
  return impl_->rows(row0, row1);
}

RasterMaps rasterize(const PitField& field, const RasterOptions& options) {
  BandRasterizer r(field, options);
  return r.rows(0, options.height);
}

}  // namespace scratch
