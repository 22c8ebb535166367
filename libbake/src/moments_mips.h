// The export's slope moments as an engine binds them for the filtered shader include
// (gl/shader_include.h, MATH.md section 16): every level of the mip chain (MATH.md 10.5's
// filter, the export's own), as one tiled, mip-mapped float OpenEXR.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scratch/roughness.h"

namespace render {
class AtomicFile;
}

namespace bake {

// The channels of the file, in the include's order: R, G, B, A = E[sx], E[sy], E[sx²],
// E[sy²] (its uMoments texture) and sxy = E[sx sy] (uMomentsXy).
inline const std::vector<std::string> kMomentChannels = {"R", "G", "B", "A", "sxy"};

// Writes each level's moments (slopes in tangent space, OpenGL convention: y towards +v)
// into `file`, 32-bit floats (the covariance is a difference of moments, which halves
// would cancel), with `attributes` and mdfbake:map = moments. Throws as
// render::writeMipmappedExr; std::invalid_argument for a level without moments.
void writeMomentsMips(render::AtomicFile& file, const std::vector<scratch::SurfaceMap>& chain,
                      std::vector<std::pair<std::string, std::string>> attributes);

}  // namespace bake
