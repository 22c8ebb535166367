#include "geom/mesh.h"

#include <cmath>
#include <numbers>

namespace render {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

void push(Mesh& m, float px, float py, float pz, float nx, float ny, float nz, float tx, float ty,
          float tz, float u, float v) {
  m.vertices.insert(m.vertices.end(), {px, py, pz, nx, ny, nz, tx, ty, tz, 1, u, v});
}

// Indices of a (cols+1) x (rows+1) grid of vertices, row-major.
void gridIndices(Mesh& m, int cols, int rows) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const uint32_t a = uint32_t(r * (cols + 1) + c), b = a + 1;
      const uint32_t d = a + uint32_t(cols + 1), e = d + 1;
      m.indices.insert(m.indices.end(), {a, b, e, a, e, d});
    }
}

}  // namespace

Mesh makePlane(float side, int segments) {
  Mesh m;
  for (int r = 0; r <= segments; ++r)
    for (int c = 0; c <= segments; ++c) {
      const float u = float(c) / float(segments), v = float(r) / float(segments);
      push(m, (u - 0.5f) * side, (v - 0.5f) * side, 0, 0, 0, 1, 1, 0, 0, u, v);
    }
  gridIndices(m, segments, segments);
  return m;
}

Mesh makeSphere(float radius, int segments) {
  Mesh m;
  const int cols = 2 * segments, rows = segments;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= cols; ++c) {
      const float u = float(c) / float(cols), v = float(r) / float(rows);
      const float theta = kPi * (1 - v), phi = 2 * kPi * u;
      const float st = std::sin(theta), ct = std::cos(theta), sp = std::sin(phi),
                  cp = std::cos(phi);
      push(m, radius * st * cp, radius * ct, -radius * st * sp, st * cp, ct, -st * sp, -sp, 0, -cp,
           u, v);
    }
  gridIndices(m, cols, rows);
  return m;
}

Mesh makeTorus(float majorRadius, float minorRadius, int segments, int uRepeat) {
  Mesh m;
  const int cols = 2 * segments, rows = segments;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= cols; ++c) {
      const float a = 2 * kPi * float(c) / float(cols), b = 2 * kPi * float(r) / float(rows);
      const float ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
      const float ring = majorRadius + minorRadius * cb;
      push(m, ring * ca, minorRadius * sb, -ring * sa, cb * ca, sb, -cb * sa, -sa, 0, -ca,
           float(uRepeat) * float(c) / float(cols), float(r) / float(rows));
    }
  gridIndices(m, cols, rows);
  return m;
}

}  // namespace render
