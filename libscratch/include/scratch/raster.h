// Rasterisation of a PitField into in-memory maps: normal, height, pit id, coverage and
// LEAN slope moments (Olano and Baker 2010), each texel the average of a stratified set
// of sub-samples.
//
// Texel (i, j) (column i, row j, row 0 at the top) covers u in [i/W, (i+1)/W) and
// v in [1 - (j+1)/H, 1 - j/H]. It is split into N×N strata; sub-sample (a, b) lies at
// ((a + ξ)/N, (b + η)/N) inside the texel (b counted downwards), ξ, η = 0.5 with
// `centred`, otherwise drawn from a hash of the seed, of (i, j) modulo the tile size
// (64 / N texels, so the jitter pattern repeats every 64 sub-samples, which a regular
// grid does every one) and of (a, b): never from the thread count or the band.
//
// Cost: pits are binned into tiles of about 64×64 sub-samples; a tile visits only the
// pits whose footprint (row by row, not just its bounding box) meets it. The work is
// proportional to W·H·N² plus the sub-samples the pits cover, never to pits × texels.
// Tiles run in parallel (TBB); every texel is computed by one thread in a fixed order,
// so the maps are bitwise identical whatever the thread count.
//
// Precision: the depth test and the normals are evaluated in float on coordinates local
// to the tile, the pit centre kept as a float pair (about 1e-7 relative error in q and
// in the normal; near a rim, where z = sqrt(1 - |q|²), the height and normal errors grow
// as 1e-7 / z). Texel averages are float sums in a fixed order.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "scratch/pits.h"

namespace scratch {

// What a texel's normal holds (MATH.md section 10.4): the mean of its sub-samples' unit
// normals renormalised (Unit: what engines expect of a normal map; the spread the length
// held is in the slope moments, wantMoments), or that mean as it is (Mean: |n̄| <= 1,
// Toksvig's factor).
enum class NormalLength { Unit, Mean };

struct RasterOptions {
  int width = 1024, height = 1024;
  int samples = 4;       // N: N×N sub-samples per texel, 1 to 16
  bool centred = false;  // sub-samples at the centres of their strata (no jitter)
  uint64_t seed = 1;     // of the jitter
  // Which maps to fill besides the normals.
  bool wantHeight = true;
  bool wantIds = false;
  bool wantCoverage = false;
  bool wantMoments = false;
  NormalLength normalLength = NormalLength::Unit;
  double maxSlope = kDefaultMaxSlope;  // the limit of slope lengths in the moments
  // Called from worker threads with the share done in [0, 1]; returning false cancels.
  std::function<bool(double)> progress;
};

// Row-major, row 0 at the top.
struct RasterMaps {
  int width = 0, rows = 0;  // texels across and down
  bool cancelled = false;
  // 3 floats a texel: the mean of the sub-samples' unit normals, renormalised with
  // NormalLength::Unit; with Mean not (its length, <= 1, says how much the normals under
  // the texel disagree: Toksvig's factor).
  std::vector<float> normal;
  // Mean H of the sub-samples, tile units, <= 0.
  std::vector<float> height;
  // The pit that wins the most sub-samples among the carved ones, as index + 1 (ties:
  // the lower index); 0 where no sub-sample is carved. Then, and only then, height is 0,
  // coverage is 0 and the normal is exactly (0, 0, 1).
  std::vector<uint32_t> ids;
  // Share of the sub-samples carved, in [0, 1].
  std::vector<float> coverage;
  // 5 floats a texel: E[sx], E[sy], E[sx²], E[sy²], E[sx·sy] of the slope s = -∇H of
  // the sub-samples (each limited to length maxSlope). The covariance a LEAN renderer
  // filters with is E[s sᵀ] - E[s] E[s]ᵀ.
  std::vector<float> moments;
};

// Throws std::invalid_argument for a size outside [1, 65536] or samples outside [1, 16].
RasterMaps rasterize(const PitField& field, const RasterOptions& options);

// The same maps a band of rows at a time, so that a writer can encode one band while the
// next is computed (and a large map needs no full-size buffers). The pits are binned
// once, at construction; `field` must outlive the rasterizer. Concatenating the bands
// gives rasterize()'s maps bit for bit. Not thread-safe: one rows() call at a time.
class BandRasterizer {
 public:
  BandRasterizer(const PitField& field, const RasterOptions& options);  // throws as rasterize()
  ~BandRasterizer();
  BandRasterizer(const BandRasterizer&) = delete;
  BandRasterizer& operator=(const BandRasterizer&) = delete;

  // Bands start at multiples of this many texel rows (the tile height).
  int bandRows() const;
  // Texel rows [row0, row1): maps of width × (row1 - row0), row 0 = map row row0. row0
  // and row1 are multiples of bandRows() (row1 may be the height). progress (options)
  // reports the share of the whole map done so far.
  RasterMaps rows(int row0, int row1);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scratch
