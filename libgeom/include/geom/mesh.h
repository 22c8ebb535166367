// The preview's triangle meshes: procedural (plane, sphere, torus) or read from a file
// (mesh_file.h), with the tangent frame the shaders need. Texture space follows MATH.md
// section 1: u to the right, v up, and the tangent is dP/du (the direction of +u on the
// surface), normalised; the bitangent is sign · (n × t), sign = ±1 (MATH.md section 12).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace render {

struct Mesh {
  // position 3, normal 3, tangent 3, bitangent sign 1 (+1: n × t is +v), uv 2
  static constexpr int kFloatsPerVertex = 12;
  static constexpr int kPosition = 0, kNormal = 3, kTangent = 6, kSign = 9, kUv = 10;
  std::vector<float> vertices;
  std::vector<uint32_t> indices;  // triangles, counter-clockwise seen from outside
  size_t vertexCount() const { return vertices.size() / kFloatsPerVertex; }
};

// A square of side `side` in the xy plane facing +z, u along +x, v along +y.
Mesh makePlane(float side, int segments);
// A UV sphere about the origin; u runs around the y axis (u = 0.75 faces +z, so a camera
// on +z sees u to the right and v up), v from the south pole (0) to the north pole (1).
Mesh makeSphere(float radius, int segments);
// A torus about the y axis; u around the ring (uRepeat times), v around the tube.
Mesh makeTorus(float majorRadius, float minorRadius, int segments, int uRepeat = 3);

}  // namespace render
