// The export tests' pitted surface: twelve pits with strong walls, drawn with their slope
// moments (two samples a texel), shared by the fit and the fitted mips' tests.
#pragma once

#include <vector>

#include "scratch/raster.h"

namespace testing_export {

inline scratch::SurfaceMap pittedMap(int side) {
  std::vector<scratch::Pit> pits;
  for (int k = 0; k < 12; ++k) {
    scratch::Pit p;
    p.centre = {(k % 4 + 0.5) / 4, (k / 4 + 0.5) / 3};
    p.radius = 0.08;
    p.depth = 0.8;
    p.angle = 0.3 * k;
    p.stretch = 1 + 0.1 * k;
    pits.push_back(p);
  }
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 2;
  o.wantMoments = true;
  return scratch::surfaceFromRaster(scratch::rasterize(scratch::PitField(pits), o));
}

}  // namespace testing_export
