// MikkTSpace tangents (render/mesh_tangents.h) on meshes with analytic frames: the
// generated tangent and bitangent sign against the frame the mesh was built from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "geom/mesh_tangents.h"
#include "mesh_builders.h"

namespace {

using render::Mesh;
using testing_mesh::F;
using testing_mesh::Frame;

// Clears the tangents, generates them, and compares with the built ones (the copies of
// split vertices against the original's expected frame, with the sign of their faces).
// `interiorFrom`: vertices of grid columns below it or above cols - it are not compared
// (a border vertex has faces on one side only; the chord of that side, made orthogonal
// to a tilted normal, leaves the row: a discretisation error, not the algorithm's).
void expectFramesMatch(Mesh m, double tol, size_t expectSplits, int cols = 0,
                       int interiorFrom = 0) {
  const Mesh expected = m;
  for (size_t i = 0; i < m.vertexCount(); ++i)
    for (int c = 0; c < 4; ++c) m.vertices[i * F + Mesh::kTangent + size_t(c)] = 0;
  const render::TangentStats st = render::generateTangents(m);
  EXPECT_EQ(st.splitVertices, expectSplits);
  EXPECT_EQ(st.degenerateUvFaces, 0u);
  EXPECT_EQ(m.vertexCount(), expected.vertexCount() + expectSplits);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const float* v = &m.vertices[i * F];
    // The vertex's position and uv tell which built vertex it is (copies keep both).
    size_t j = i;
    if (i >= expected.vertexCount())
      for (j = 0; j < expected.vertexCount(); ++j)
        if (std::equal(v, v + 3, &expected.vertices[j * F]) &&
            std::equal(v + Mesh::kUv, v + F, &expected.vertices[j * F + Mesh::kUv]))
          break;
    ASSERT_LT(j, expected.vertexCount());
    const float* e = &expected.vertices[j * F];
    const double len = std::hypot(v[6], v[7], v[8]);
    EXPECT_NEAR(len, 1.0, 1e-6) << "vertex " << i;
    EXPECT_NEAR(v[6] * v[3] + v[7] * v[4] + v[8] * v[5], 0.0, 1e-6) << "t . n, vertex " << i;
    const int column = cols > 0 ? int(i % size_t(cols + 1)) : 0;
    const bool compared = column >= interiorFrom && column <= cols - interiorFrom;
    if (compared && i < expected.vertexCount() &&
        (expectSplits == 0 || e[Mesh::kSign] == v[Mesh::kSign])) {
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(v[6 + c], e[6 + c], tol) << "vertex " << i << " component " << c;
      EXPECT_EQ(v[Mesh::kSign], e[Mesh::kSign]) << "vertex " << i;
    }
  }
}

TEST(Tangents, PlaneMatchesDpDu) {
  expectFramesMatch(testing_mesh::grid(8, 6, testing_mesh::planeAt), 1e-6, 0);
}

TEST(Tangents, CylinderMatchesTheAnalyticFrame) {
  expectFramesMatch(testing_mesh::grid(24, 4, testing_mesh::cylinderAt), 1e-5, 0);
}

TEST(Tangents, SpherePatchMatchesTheAnalyticFrame) {
  expectFramesMatch(testing_mesh::grid(16, 12, testing_mesh::spherePatchAt), 1e-5, 0, 16, 1);
}

// A sphere patch with v = 3 r + s / 2: dP/du holds v, so r falls by ds / 6 as s grows and
// the tangent is P_s - P_r / 6 made unit, off the grid's rows. The flat faces give it to
// the discretisation's accuracy: the worst error over interior vertices, second order in
// the grid step (about quartered on a grid twice as fine).
double shearedWorst(int cols, int rows) {
  Mesh m = testing_mesh::grid(cols, rows, testing_mesh::spherePatchAt);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    float* uv = &m.vertices[i * F + Mesh::kUv];
    uv[1] = 3 * uv[1] + 0.5f * uv[0];
  }
  render::generateTangents(m);
  double worst = 0;
  for (int r = 1; r < rows; ++r)
    for (int c = 1; c < cols; ++c) {
      const float* v = &m.vertices[size_t(r * (cols + 1) + c) * F];
      const double phi = 0.5 * M_PI * c / cols,
                   lat = (double(r) / rows - 0.5) * (80.0 * M_PI / 180);
      const double k = 80.0 * M_PI / 180;
      const double ps[3] = {-0.5 * M_PI * std::cos(lat) * std::sin(phi), 0,
                            -0.5 * M_PI * std::cos(lat) * std::cos(phi)};
      const double pr[3] = {-k * std::sin(lat) * std::cos(phi), k * std::cos(lat),
                            k * std::sin(lat) * std::sin(phi)};
      double t[3], len = 0;
      for (int j = 0; j < 3; ++j) {
        t[j] = ps[j] - pr[j] / 6;
        len += t[j] * t[j];
      }
      for (int j = 0; j < 3; ++j)
        worst = std::max(worst, std::abs(v[6 + j] - t[j] / std::sqrt(len)));
      EXPECT_EQ(v[Mesh::kSign], 1.0f);
    }
  return worst;
}

TEST(Tangents, SpherePatchWithShearedUvsConverges) {
  const double coarse = shearedWorst(32, 24), fine = shearedWorst(64, 48);
  std::printf("[tangents] sheared UVs: worst error %.2e at 32 x 24, %.2e at 64 x 48\n", coarse,
              fine);
  EXPECT_LT(coarse, 1e-4);
  EXPECT_LT(fine, 0.35 * coarse);
}

TEST(Tangents, MirroredUvsSplitTheSeamAndFlipTheSign) {
  // 8 columns: the mirror line x = 0 is column 4, 7 vertices tall.
  const Mesh built = testing_mesh::grid(8, 6, testing_mesh::mirroredPlaneAt);
  Mesh m = built;
  const render::TangentStats st = render::generateTangents(m);
  EXPECT_EQ(st.splitVertices, 7u);
  EXPECT_EQ(m.vertexCount(), built.vertexCount() + 7);
  size_t neg = 0, pos = 0;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const float* v = &m.vertices[i * F];
    const bool left = v[0] < -1e-6f, seam = std::abs(v[0]) <= 1e-6f;
    // Bitangent sign agrees with the UV orientation: -1 on the mirrored half.
    if (left) {
      EXPECT_EQ(v[Mesh::kSign], -1.0f) << "vertex " << i;
    } else if (!seam) {
      EXPECT_EQ(v[Mesh::kSign], 1.0f) << "vertex " << i;
    }
    // The tangent points along +u: -x on the mirrored half, +x elsewhere, copies included.
    EXPECT_NEAR(v[6], v[Mesh::kSign], 1e-6) << "vertex " << i;
    EXPECT_NEAR(v[7], 0.0, 1e-6);
    (v[Mesh::kSign] < 0 ? neg : pos)++;
    // sign · (n × t) is dP/dv = +y on both halves.
    const double by = v[Mesh::kSign] * (v[5] * v[6] - v[3] * v[8]);
    EXPECT_NEAR(by, 1.0, 1e-6) << "vertex " << i;
  }
  EXPECT_EQ(neg, 4u * 7 + 7);  // the left columns and the seam's copies
  EXPECT_EQ(pos, 4u * 7 + 7);
  // Every face uses vertices of one sign only.
  for (size_t f = 0; f < m.indices.size(); f += 3) {
    std::set<float> signs;
    for (int k = 0; k < 3; ++k)
      signs.insert(m.vertices[size_t(m.indices[f + size_t(k)]) * F + Mesh::kSign]);
    EXPECT_EQ(signs.size(), 1u) << "face " << f / 3;
  }
}

TEST(Tangents, ReversedUvWindingGivesNegativeSign) {
  // The plane with v running down: n × t = +y is -v, so the sign is -1 and t stays +x.
  Mesh m = testing_mesh::grid(4, 4, testing_mesh::planeAt);
  for (size_t i = 0; i < m.vertexCount(); ++i)
    m.vertices[i * F + Mesh::kUv + 1] = 1 - m.vertices[i * F + Mesh::kUv + 1];
  render::generateTangents(m);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    EXPECT_EQ(m.vertices[i * F + Mesh::kSign], -1.0f);
    EXPECT_NEAR(m.vertices[i * F + Mesh::kTangent], 1.0, 1e-6);
  }
}

}  // namespace
