// The pit maps the export tests share, in libscratch's terms only (no file formats).
#pragma once

#include <cstdint>
#include <numbers>

#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace export_test {

// The unit normals and moments of `count` pits of `d` (stream `seed`), rasterised at 4×4
// sub-samples a texel on a side × side tile.
inline scratch::SurfaceMap surfaceOf(const scratch::PitDistribution& d, uint64_t count,
                                     uint64_t seed, int side) {
  scratch::GenerateOptions g;
  g.count = count;
  g.seed = seed;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 4;
  o.wantMoments = true;
  return scratch::surfaceFromRaster(scratch::rasterize(field, o));
}

// Brushed scratches along u, coarser than `mdfbake pits --preset fig4-brushed` (long,
// thin, of mixed depth), on a side × side tile.
inline scratch::SurfaceMap brushedMap(int side, uint64_t seed = 7) {
  scratch::PitDistribution d;
  d.radius = {0.003, 0.012, true};
  d.depth = {0.1, 0.6, false};
  d.stretch = {8, 30, false};
  d.orientation = scratch::Orientation::Brushed;
  d.jitter = {-0.05, 0.05, false};
  return surfaceOf(d, 400, seed, side);
}

// `mdfbake pits --preset fig4-brushed` (cli/cmd_pits.cpp): 500 scratches of radius
// 0.002 to 0.004, depth ratio 0.5 to 1, stretched 25 to 60 times along u (jitter 2°),
// at 1024².
inline scratch::SurfaceMap fig4Brushed(int side = 1024, uint64_t seed = 1) {
  scratch::PitDistribution d;
  d.radius = {0.002, 0.004, false};
  d.depth = {0.5, 1, false};
  d.stretch = {25, 60, false};
  d.orientation = scratch::Orientation::Brushed;
  d.jitter = {-2 * std::numbers::pi / 180, 2 * std::numbers::pi / 180, false};
  return surfaceOf(d, 500, seed, side);
}

}  // namespace export_test
