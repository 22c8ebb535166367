// Texture coordinates of a mesh that has none, and the stretch of a mesh's UVs (MATH.md
// section 14). Pure geometry, no I/O: generateUvs (CGAL's LSCM, in the render_cgal
// library) cuts the mesh into disc-shaped charts, parameterizes each and packs them into
// [0,1]²; uvStretch (render_mesh) measures any mesh's UVs.
#pragma once

#include "render/mesh.h"

#include <cstddef>

namespace render {

struct UvOptions {
  // A chart's faces have normals within this angle (degrees) of its first face's normal
  // (MATH.md section 14, step 1). Under 90 keeps each chart a height field over a plane.
  double chartConeDeg = 60;
  // The gap between charts, and between a chart and the square's border, in UV units of
  // the packed [0,1]² (1/128: two texels of a 256² map).
  double margin = 1.0 / 128;
};

struct UvCharts {
  size_t charts = 0;
  size_t splitCharts = 0;    // charts cut in two because their region was not a disc
  size_t addedVertices = 0;  // copies of vertices made where charts meet (the seams)
  double scale = 0;          // UV units per scene unit, the same in every chart
};

// Fills the uv of every vertex of `mesh` (MATH.md section 14): charts grown by normal
// cone, each a topological disc, parameterized by least-squares conformal maps (Lévy et
// al. 2002; CGAL's LSCM_parameterizer_3), scaled to one texel density, and shelf-packed
// into [0,1]² with opts.margin around each. A vertex on a chart border is copied once per
// chart. Positions, normals and the order of the faces are kept; the tangent fields are
// left as they are (run generateTangents afterwards). Throws std::invalid_argument for a
// mesh without faces.
UvCharts generateUvs(Mesh& mesh, const UvOptions& opts = {});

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
