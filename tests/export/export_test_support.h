// Shared by the export tests: a periodic brushed map with its moments and mip chain, and
// views of the chain for librender's encoders.
#pragma once

#include <vector>

#include "render/texture_export.h"
#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"

namespace export_test {

// Brushed scratches along u, as `mdfbake pits --preset fig4-brushed` makes them (long,
// thin, of mixed depth), on a side × side tile.
inline scratch::SurfaceMap brushedMap(int side, uint64_t seed = 7) {
  scratch::PitDistribution d;
  d.radius = {0.003, 0.012, true};
  d.depth = {0.1, 0.6, false};
  d.stretch = {8, 30, false};
  d.orientation = scratch::Orientation::Brushed;
  d.jitter = {-0.05, 0.05, false};
  scratch::GenerateOptions g;
  g.count = 400;
  g.seed = seed;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 4;
  o.wantMoments = true;
  return scratch::surfaceFromRaster(scratch::rasterize(field, o));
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
  d.jitter = {-2 * 3.14159265358979 / 180, 2 * 3.14159265358979 / 180, false};
  scratch::GenerateOptions g;
  g.count = 500;
  g.seed = seed;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 4;
  o.wantMoments = true;
  return scratch::surfaceFromRaster(scratch::rasterize(field, o));
}

inline render::MipChainView normalViews(const std::vector<scratch::SurfaceMap>& levels) {
  render::MipChainView v;
  for (const auto& l : levels) v.push_back({l.width, l.height, 3, l.normal.data()});
  return v;
}

}  // namespace export_test
