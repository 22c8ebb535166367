// Tangent frames of a triangle mesh by the MikkTSpace algorithm (MATH.md section 12),
// what glTF prescribes where a mesh has no tangents. Pure math, no I/O.
#pragma once

#include "geom/mesh.h"

#include <cstddef>

namespace render {

struct TangentStats {
  size_t splitVertices = 0;      // vertices duplicated because their faces' UV orientations differ
  size_t degenerateUvFaces = 0;  // faces of zero UV area: no tangent of their own
};

// Fills the tangent (dP/du made orthogonal to the vertex normal, unit) and the bitangent
// sign of every vertex of `mesh` from its positions, normals and UVs. A vertex whose faces
// have both UV orientations (a mirror seam) is split into one copy per orientation, the
// faces of negative orientation moved to the copy. Positions, normals and UVs are kept;
// normals must be unit.
TangentStats generateTangents(Mesh& mesh);

}  // namespace render
