// The stretch of a mesh's UVs (MATH.md section 14). Pure geometry, no I/O; the UVs of a
// mesh that has none are cgal/uv_charts.h's.
#pragma once

#include "geom/mesh.h"

#include <cstddef>

namespace render {

// The stretch of a mesh's UVs (MATH.md section 14): per triangle the singular values
// σmax ≥ σmin of the Jacobian of its map from the surface (scene units) to UV, divided by
// `scale`, so that an isometry up to the mesh's mean UV scale gives 1 and 1.
struct UvStretch {
  double area = 0, uvArea = 0;  // surface area (scene units²) and UV area, summed over triangles
  double scale = 0;             // sqrt(uvArea / area): UV units per scene unit
  double sigmaMin = 0, sigmaMax = 0;  // the smallest σmin and the largest σmax of any triangle
  // σmax / σmin, the anisotropic stretch a round pit takes on the surface: area-weighted
  // quantiles (50 %, 90 %, 99 %) and the largest (infinite where a triangle has no UV area).
  double anisotropyP50 = 1, anisotropyP90 = 1, anisotropyP99 = 1, anisotropyMax = 1;
  double threshold = 0;           // the anisotropy the caller warns above
  double areaAboveThreshold = 0;  // fraction of the surface area whose anisotropy exceeds it
  size_t trianglesAboveThreshold = 0;
  size_t flippedTriangles = 0;  // UV orientation opposite to the majority's (mirrored charts)
  size_t zeroUvTriangles = 0;   // triangles of no UV area
};

// The stretch of `mesh`'s UVs; `threshold` is the anisotropy σmax/σmin above which a
// triangle counts as distorting pits.
UvStretch uvStretch(const Mesh& mesh, double threshold = 1.25);

}  // namespace render
