// libscratch's pit fields as the reference renderer's surface (reference.h): the same
// analytic height and normal (scratch::samplePit, MATH.md section 7), with the pits binned
// on a uniform grid of the tile so that a point query visits only the pits whose footprint
// box meets its bin (PitField::at is O(pits)). libscratch stays free of Embree: the
// adapter lives here.
#pragma once

#include <memory>

#include "reference/reference.h"
#include "scratch/pits.h"

namespace render {

// The field keeps `field` alive (shared ownership), so the returned functions can outlive
// the caller's copy. Bins: about `pitsPerBin` footprints per bin on average, at most
// 1024² bins. smallestFeature is the smallest pit radius (the semi-axis across).
SurfaceField pitSurface(std::shared_ptr<const scratch::PitField> field, double pitsPerBin = 2);

}  // namespace render
