// Mip chains of a SurfaceMap (roughness.h) filtered for normals: MATH.md section 10.5.
// Each level is made from the level above: the slope moments are averaged (the moments
// of the union of the footprints, so the covariance grows by the spread between the
// texels averaged: the length the mean normal lost), the mean of the unit normals is
// renormalised. The tile is periodic and the filter wraps, so every level tiles without
// a seam. Pure math: no I/O.
#pragma once

#include <vector>

#include "scratch/roughness.h"

namespace scratch {

enum class MipFilter {
  // Each texel the exact area average of its footprint on the level above (2×2 texels
  // for an even side, 2.5 with fractional weights at the ends for an odd one).
  Box,
  // The separable tent (1, 3, 3, 1) / 8 over 4 texels of the level above, wrapping at
  // the edges (smoother; needs even sides at every level that is halved).
  Tent,
};

struct MipOptions {
  MipFilter filter = MipFilter::Box;
};

// Levels below a width × height map, down to 1×1: floor(log2(max(width, height))) + 1,
// the base included (as KTX2 and OpenEXR count them).
int mipLevelCount(int width, int height);

// The size of level `level`: max(1, side >> level) per side.
int mipSide(int side, int level);

// The next level of `map` (size mipSide(·, 1)). Moments are averaged when `map` has
// them, left empty when it has none. Throws std::invalid_argument for a map whose sizes
// disagree, or an odd side (> 1) with MipFilter::Tent (the message names the level
// size and says that Box takes any size).
SurfaceMap downsample(const SurfaceMap& map, const MipOptions& options = {});

// [base, level 1, ..., 1×1] (pass the base by std::move to spare a copy). Parallel (TBB); the
// levels do not depend on the thread count. Throws as downsample().
std::vector<SurfaceMap> surfaceMips(SurfaceMap base, const MipOptions& options = {});

}  // namespace scratch
