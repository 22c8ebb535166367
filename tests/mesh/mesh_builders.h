// Meshes with known tangent frames, built in the tests (render::Mesh layout).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "geom/mesh.h"

namespace testing_mesh {

// Floats a vertex takes in a Mesh (geom/mesh.h).
inline constexpr int F = render::Mesh::kFloatsPerVertex;

struct Frame {
  double p[3], n[3], t[3], uv[2];
  double sign;  // +1: n × t is +v
};

// A (cols+1) x (rows+1) grid of vertices from frameAt(s, r) with s, r in [0, 1], two
// counter-clockwise triangles per cell (the diagonal from (c, r) to (c+1, r+1)).
inline render::Mesh grid(int cols, int rows, const std::function<Frame(double, double)>& frameAt) {
  render::Mesh m;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= cols; ++c) {
      const Frame f = frameAt(double(c) / cols, double(r) / rows);
      m.vertices.insert(m.vertices.end(),
                        {float(f.p[0]), float(f.p[1]), float(f.p[2]), float(f.n[0]), float(f.n[1]),
                         float(f.n[2]), float(f.t[0]), float(f.t[1]), float(f.t[2]), float(f.sign),
                         float(f.uv[0]), float(f.uv[1])});
    }
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const uint32_t a = uint32_t(r * (cols + 1) + c), b = a + 1, d = a + uint32_t(cols + 1),
                     e = d + 1;
      m.indices.insert(m.indices.end(), {a, b, e, a, e, d});
    }
  return m;
}

// The analytic frames.
inline Frame planeAt(double s, double r) {
  return {{2 * s - 1, 2 * r - 1, 0}, {0, 0, 1}, {1, 0, 0}, {s, r}, 1};
}
// A cylinder about y, radius 1, s around (u = s): dP/du points along -sin, 0, -cos as the
// preview sphere's does, the outward normal (cos, 0, -sin), v up the axis.
inline Frame cylinderAt(double s, double r) {
  const double a = 2 * M_PI * s * 0.75;  // three quarters of a turn: no seam
  return {{std::cos(a), 2 * r, -std::sin(a)},
          {std::cos(a), 0, -std::sin(a)},
          {-std::sin(a), 0, -std::cos(a)},
          {s, r},
          1};
}
// A sphere patch of longitude 0..90 degrees, latitude -40..40 degrees.
inline Frame spherePatchAt(double s, double r) {
  const double phi = 0.5 * M_PI * s, lat = (r - 0.5) * (80.0 * M_PI / 180);
  const double cl = std::cos(lat), sl = std::sin(lat);
  return {{cl * std::cos(phi), sl, -cl * std::sin(phi)},
          {cl * std::cos(phi), sl, -cl * std::sin(phi)},
          {-std::sin(phi), 0, -std::cos(phi)},
          {s, r},
          1};
}
// A plane whose left half is the mirror of its right half in u (u = |x|): dP/du = -x and
// the bitangent sign -1 on the left.
inline Frame mirroredPlaneAt(double s, double r) {
  const double x = 2 * s - 1;
  return {{x, 2 * r - 1, 0},
          {0, 0, 1},
          {x < 0 ? -1.0 : 1.0, 0, 0},
          {std::abs(x), r},
          x < 0 ? -1.0 : 1.0};
}

}  // namespace testing_mesh
