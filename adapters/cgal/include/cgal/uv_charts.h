// Texture coordinates of a mesh that has none (MATH.md section 14): CGAL's LSCM cuts the
// mesh into disc-shaped charts, parameterizes each and packs them into [0,1]².
#pragma once

#include "geom/mesh.h"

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

}  // namespace render
