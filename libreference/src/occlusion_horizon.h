// The horizon estimator of ambientOcclusion (occlusion.h, MATH.md section 10.9): line
// sweeps over the periodic height field, one a direction.
#pragma once

#include <vector>

#include "reference/occlusion.h"

namespace render {

// Index i wrapped onto 0..n-1: the height field is periodic.
inline int wrap(int i, int n) {
  return ((i % n) + n) % n;
}

// Occlusion per texel from the horizons of input.rays azimuths (occlusion.h's contract:
// row-major, the same bytes for any thread count, empty when progress stopped it).
std::vector<float> horizonOcclusion(const OcclusionInput& input);

}  // namespace render
