// Tabulation of the deformed MDF into lookup tables, layout v1 (docs/lut-format.md),
// and the interpolated lookup a shader performs on such a table.
//
// Layout v1: a (M·N)×(M·N) image made of M×M tiles of N×N texels. Tile (i, j) holds the
// tilt Δ = concentric(2(i+0.5)/M - 1, 1 - 2(j+0.5)/M); texel (a, b) inside it the disk
// point q = concentric(2(a+0.5)/N - 1, 1 - 2(b+0.5)/N). Column X = i·N + a, row
// Y = j·N + b, row 0 at the top. The aniso base table is a single N×N tile.
//
// Pure math: the table is an in-memory image; writing it is the adapters' business
// (oiio/image_io.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "mdf/variants.h"

namespace mdf {

enum class LutContent {
  Mdf,   // one channel: D̃(q; Δ) of the variant
  Warp,  // three channels: T⁻¹(q; Δ).x, T⁻¹(q; Δ).y and the Jacobian factor of
         // radialJacobianFactor(); independent of the material
};

constexpr std::string_view lutContentName(LutContent c) {
  return c == LutContent::Mdf ? "mdf" : "warp";
}

struct LutLayout {
  int deltaRes = 1;  // M, tiles per side (1 for the aniso base table)
  int hRes = 64;     // N, texels per tile side

  int64_t side() const { return int64_t(deltaRes) * hRes; }
  int64_t texels() const { return side() * side(); }
  static int channels(LutContent c) { return c == LutContent::Mdf ? 1 : 3; }
};

// Tile centres and texel centres of layout v1.
Vec2<double> lutDelta(const LutLayout& layout, int i, int j);
Vec2<double> lutPoint(const LutLayout& layout, int a, int b);

// A table in memory: row-major, row 0 at the top, `channels` interleaved floats.
struct LutImage {
  LutLayout layout;
  LutContent content = LutContent::Mdf;
  int channels = 1;
  std::vector<float> pixels;

  float at(int64_t x, int64_t y, int channel = 0) const {
    return pixels[size_t((y * layout.side() + x) * channels + channel)];
  }
};

struct TabulateOptions {
  // Called from worker threads with the share done in [0, 1]; returning false cancels
  // (tabulate then returns an empty image). May be empty.
  std::function<bool(double)> progress;
};

namespace detail {
// Sizes `pixels` to n zeroed floats the way tabulate() allocates its table (src/lut.cpp:
// the capacity marked for transparent huge pages on Linux before the zero-fill). Declared
// here for bench/bench_lut.cpp, which times it.
void resizeZeroed(std::vector<float>& pixels, size_t n);
}  // namespace detail

// Tabulates variant v (content Mdf) or the warp (content Warp; v and lobe are then
// ignored) in double precision, stored as float. Runs on the calling TBB arena; the
// result does not depend on the number of threads. Preconditions (the caller checks
// and reports): 1 <= deltaRes, 1 <= hRes, finite exponents >= 0.
LutImage tabulate(LutContent content, Variant v, Lobe<double> lobe, const LutLayout& layout,
                  const TabulateOptions& options = {});

// The interpolated lookup a shader does: bilinear inside each of the four tiles around
// Δ (texel centres clamped to the tile, as with a half-texel inset), then bilinear
// across the tiles. For content Warp, channel selects the component.
// q and Δ are disk points (|q| <= 1, |Δ| < 1).
float lookupLut(const LutImage& lut, Vec2<double> q, Vec2<double> delta, int channel = 0);

}  // namespace mdf
