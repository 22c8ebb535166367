// UVs made for meshes without them (render/mesh_uv.h, MATH.md section 14): a flat disc
// and an open cylinder built here, parameterized with bounded stretch, their charts
// inside [0,1]² without overlap, and a pits field sampled on them continuous everywhere
// but across the chart borders; the stretch measure on known maps; the zero-area UV chart
// refusal of a file's UVs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "cgal/uv_charts.h"
#include "geom/mesh_tangents.h"
#include "geom/mesh_uv.h"
#include "mesh_builders.h"
#include "mesh_writers.h"
#include "meshio/mesh_file.h"
#include "scratch/pits.h"

namespace {

using render::Mesh;
using testing_mesh::F;

void addVertex(Mesh& m, double x, double y, double z, double nx, double ny, double nz) {
  m.vertices.insert(m.vertices.end(), {float(x), float(y), float(z), float(nx), float(ny),
                                       float(nz), 0, 0, 0, 1, 0, 0});
}

// A flat disc of radius 1 facing +z: a centre and `rings` rings of `sectors` vertices.
Mesh disc(int rings, int sectors) {
  Mesh m;
  addVertex(m, 0, 0, 0, 0, 0, 1);
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      const double a = 2 * M_PI * s / sectors, rad = double(r) / rings;
      addVertex(m, rad * std::cos(a), rad * std::sin(a), 0, 0, 0, 1);
    }
  auto at = [&](int r, int s) {
    return r == 0 ? 0u : uint32_t(1 + (r - 1) * sectors + (s % sectors));
  };
  for (int s = 0; s < sectors; ++s)
    m.indices.insert(m.indices.end(), {at(0, 0), at(1, s), at(1, s + 1)});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < sectors; ++s)
      m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s),
                                         at(r + 1, s + 1), at(r, s + 1)});
  return m;
}

// An open cylinder about y, radius 1, height 2, all the way round (the ring closes on
// its first vertex: no seam in the input), outward normals.
Mesh cylinder(int sectors, int rows) {
  Mesh m;
  for (int r = 0; r <= rows; ++r)
    for (int s = 0; s < sectors; ++s) {
      const double a = 2 * M_PI * s / sectors;
      addVertex(m, std::cos(a), 2.0 * r / rows - 1, -std::sin(a), std::cos(a), 0, -std::sin(a));
    }
  auto at = [&](int r, int s) { return uint32_t(r * sectors + (s % sectors)); };
  for (int r = 0; r < rows; ++r)
    for (int s = 0; s < sectors; ++s)
      m.indices.insert(m.indices.end(), {at(r, s), at(r, s + 1), at(r + 1, s + 1), at(r, s),
                                         at(r + 1, s + 1), at(r + 1, s)});
  return m;
}

// A flat ring facing +z, radii 0.5 and 1: one normal cone, but not a disc.
Mesh annulus(int rings, int sectors) {
  Mesh m;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < sectors; ++s) {
      const double a = 2 * M_PI * s / sectors, rad = 0.5 + 0.5 * r / rings;
      addVertex(m, rad * std::cos(a), rad * std::sin(a), 0, 0, 0, 1);
    }
  auto at = [&](int r, int s) { return uint32_t(r * sectors + (s % sectors)); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < sectors; ++s)
      m.indices.insert(m.indices.end(), {at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s),
                                         at(r + 1, s + 1), at(r, s + 1)});
  return m;
}

// A torus about y, radii 1 and 0.4, closed in both directions (genus 1).
Mesh torus(int sectors, int rings) {
  Mesh m;
  for (int i = 0; i < sectors; ++i)
    for (int j = 0; j < rings; ++j) {
      const double a = 2 * M_PI * i / sectors, b = 2 * M_PI * j / rings;
      const double nx = std::cos(b) * std::cos(a), ny = std::sin(b),
                   nz = -std::cos(b) * std::sin(a);
      addVertex(m, std::cos(a) + 0.4 * nx, 0.4 * ny, -std::sin(a) + 0.4 * nz, nx, ny, nz);
    }
  auto at = [&](int i, int j) { return uint32_t((i % sectors) * rings + (j % rings)); };
  for (int i = 0; i < sectors; ++i)
    for (int j = 0; j < rings; ++j)
      m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j),
                                         at(i + 1, j + 1), at(i, j + 1)});
  return m;
}

const float* uvOf(const Mesh& m, uint32_t v) {
  return &m.vertices[size_t(v) * F + Mesh::kUv];
}

// Whether two UV triangles overlap in more than a boundary (separating axis test on the
// six edge normals, with `eps` of slack so that touching counts as apart).
bool overlap(const float* a[3], const float* b[3], double eps) {
  for (int t = 0; t < 2; ++t) {
    const float** p = t == 0 ? a : b;
    for (int k = 0; k < 3; ++k) {
      const double nx = -(double(p[(k + 1) % 3][1]) - p[k][1]),
                   ny = double(p[(k + 1) % 3][0]) - p[k][0];
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int j = 0; j < 3; ++j) {
        const double pa = nx * a[j][0] + ny * a[j][1], pb = nx * b[j][0] + ny * b[j][1];
        lo[0] = std::min(lo[0], pa), hi[0] = std::max(hi[0], pa);
        lo[1] = std::min(lo[1], pb), hi[1] = std::max(hi[1], pb);
      }
      const double len = std::hypot(nx, ny);
      if (hi[0] <= lo[1] + eps * len || hi[1] <= lo[0] + eps * len) return false;
    }
  }
  return true;
}

// Pairs of triangles overlapping in UV (sharing no vertex), binned on a 64² grid.
size_t overlappingPairs(const Mesh& m) {
  constexpr int G = 64;
  std::vector<std::vector<uint32_t>> cell(G * G);
  const size_t nf = m.indices.size() / 3;
  auto range = [&](size_t f, int lo[2], int hi[2]) {
    for (int c = 0; c < 2; ++c) {
      float mn = 1e30f, mx = -1e30f;
      for (int k = 0; k < 3; ++k) {
        mn = std::min(mn, uvOf(m, m.indices[3 * f + size_t(k)])[c]);
        mx = std::max(mx, uvOf(m, m.indices[3 * f + size_t(k)])[c]);
      }
      lo[c] = std::clamp(int(mn * G), 0, G - 1);
      hi[c] = std::clamp(int(mx * G), 0, G - 1);
    }
  };
  for (size_t f = 0; f < nf; ++f) {
    int lo[2], hi[2];
    range(f, lo, hi);
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) cell[size_t(y * G + x)].push_back(uint32_t(f));
  }
  size_t pairs = 0;
  for (size_t f = 0; f < nf; ++f) {
    int lo[2], hi[2];
    range(f, lo, hi);
    std::vector<uint32_t> seen;
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x)
        for (uint32_t g : cell[size_t(y * G + x)]) {
          if (g <= f || std::find(seen.begin(), seen.end(), g) != seen.end()) continue;
          seen.push_back(g);
          bool shares = false;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              shares |= m.indices[3 * f + size_t(i)] == m.indices[3 * g + size_t(j)];
          if (shares) continue;
          const float* a[3] = {uvOf(m, m.indices[3 * f]), uvOf(m, m.indices[3 * f + 1]),
                               uvOf(m, m.indices[3 * f + 2])};
          const float* b[3] = {uvOf(m, m.indices[3 * g]), uvOf(m, m.indices[3 * g + 1]),
                               uvOf(m, m.indices[3 * g + 2])};
          if (overlap(a, b, 1e-7)) ++pairs;
        }
  }
  return pairs;
}

struct SeamCount {
  size_t edges = 0;        // interior edges of the surface (two faces)
  size_t jumps = 0;        // where the pits field differs between the two faces
  size_t chartBorder = 0;  // where the two faces' corners are different vertices
  size_t jumpsInsideCharts = 0;
};

// The pits field sampled at each interior edge's midpoint as each of its two faces maps
// it: a jump must be where the faces belong to different charts (different vertices).
SeamCount seams(const Mesh& m, const scratch::PitField& field, double tiling) {
  SeamCount out;
  std::map<std::array<float, 6>, std::vector<std::pair<uint32_t, uint32_t>>>
      byEdge;  // positions -> (vertex a, vertex b)
  auto pos = [&](uint32_t v) { return &m.vertices[size_t(v) * F]; };
  for (size_t f = 0; f < m.indices.size(); f += 3)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[f + size_t(k)], b = m.indices[f + size_t(k + 1) % 3];
      std::array<float, 6> key;
      std::copy(pos(a), pos(a) + 3, key.begin());
      std::copy(pos(b), pos(b) + 3, key.begin() + 3);
      std::array<float, 6> rev;
      std::copy(pos(b), pos(b) + 3, rev.begin());
      std::copy(pos(a), pos(a) + 3, rev.begin() + 3);
      if (rev < key) {
        key = rev;
        std::swap(a, b);
      }
      byEdge[key].push_back({a, b});
    }
  for (const auto& [key, sides] : byEdge) {
    if (sides.size() != 2) continue;
    ++out.edges;
    const bool border = sides[0] != sides[1];
    double h[2];
    for (int s = 0; s < 2; ++s) {
      const float *ua = uvOf(m, sides[size_t(s)].first), *ub = uvOf(m, sides[size_t(s)].second);
      h[s] =
          field.at({tiling * 0.5 * (double(ua[0]) + ub[0]), tiling * 0.5 * (double(ua[1]) + ub[1])})
              .height;
    }
    const bool jump = std::abs(h[0] - h[1]) > 1e-9;
    out.chartBorder += border;
    out.jumps += jump;
    out.jumpsInsideCharts += jump && !border;
  }
  return out;
}

scratch::PitField testPits() {
  std::vector<scratch::Pit> pits;
  for (int i = 0; i < 40; ++i)
    pits.push_back(
        {{std::fmod(0.618034 * i, 1.0), std::fmod(0.414214 * i + 0.1, 1.0)}, 0.06, 0.8, 0, 1});
  return scratch::PitField(pits);
}

// Generates the UVs and checks what every generated atlas must satisfy; returns the stretch.
render::UvStretch checkAtlas(Mesh& m, const char* name, size_t& charts) {
  const render::UvCharts c = render::generateUvs(m);
  charts = c.charts;
  render::generateTangents(m);
  for (size_t i = 0; i < m.vertexCount(); ++i)
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(m.vertices[i * F + Mesh::kUv + size_t(k)], 1.0f / 128 - 1e-6f) << name;
      EXPECT_LE(m.vertices[i * F + Mesh::kUv + size_t(k)], 1 - 1.0f / 128 + 1e-6f) << name;
    }
  EXPECT_EQ(overlappingPairs(m), 0u) << name;
  const render::UvStretch st = render::uvStretch(m);
  EXPECT_EQ(st.flippedTriangles, 0u) << name;
  EXPECT_EQ(st.zeroUvTriangles, 0u) << name;
  const SeamCount sc = seams(m, testPits(), 4);
  EXPECT_EQ(sc.jumpsInsideCharts, 0u) << name;
  EXPECT_GT(st.scale, 0) << name;
  std::printf(
      "[uv] %s: %zu triangles, %zu chart(s) (%zu cut), %zu seam vertices; sigma in [%.5f, %.5f], "
      "anisotropy max %.5f; fill %.3f of [0,1]^2; %zu of %zu interior edges on chart borders, "
      "pits field jumps on %zu\n",
      name, m.indices.size() / 3, c.charts, c.splitCharts, c.addedVertices, st.sigmaMin,
      st.sigmaMax, st.anisotropyMax, st.uvArea, sc.chartBorder, sc.edges, sc.jumps);
  return st;
}

TEST(MeshUv, DiscIsOneChartMappedWithoutStretch) {
  Mesh m = disc(12, 64);
  size_t charts = 0;
  const render::UvStretch st = checkAtlas(m, "disc", charts);
  EXPECT_EQ(charts, 1u);  // flat: one normal cone, a disc already
  // A flat chart is mapped by a similarity: stretch 1 up to rounding (bound 1 ± 1e-3).
  EXPECT_GT(st.sigmaMin, 0.999);
  EXPECT_LT(st.sigmaMax, 1.001);
  EXPECT_LT(st.anisotropyMax, 1.001);
  EXPECT_EQ(m.vertexCount(), 1u + 12 * 64);  // no seams
}

TEST(MeshUv, CylinderIsCutIntoDevelopableChartsWithBoundedStretch) {
  Mesh m = cylinder(64, 16);
  size_t charts = 0;
  const render::UvStretch st = checkAtlas(m, "cylinder", charts);
  // The 60° cone cuts the round into at least 3 charts (5 as grown from the first face:
  // the last ones are the strips left between); each unrolls isometrically, so the
  // stretch is bounded by 1 ± 1e-3 (the charts share one texel scale).
  EXPECT_GE(charts, 3u);
  EXPECT_LE(charts, 6u);
  EXPECT_GT(st.sigmaMin, 0.999);
  EXPECT_LT(st.sigmaMax, 1.001);
  EXPECT_LT(st.anisotropyMax, 1.001);
  // Seams: a vertical line of 17 vertices per chart border.
  EXPECT_LE(m.vertexCount(), 64u * 17 + charts * 17);
}

TEST(MeshUv, AnnulusIsCutIntoDiscs) {
  Mesh m = annulus(4, 64);
  size_t charts = 0;
  const render::UvStretch st = checkAtlas(m, "annulus", charts);
  EXPECT_GE(charts, 2u);  // a ring is no disc: cut at least once
  EXPECT_GT(st.sigmaMin, 0.999);
  EXPECT_LT(st.sigmaMax, 1.001);
}

TEST(MeshUv, TorusIsCutIntoDiscsWithBoundedAnisotropy) {
  Mesh m = torus(48, 16);
  size_t charts = 0;
  const render::UvStretch st = checkAtlas(m, "torus", charts);
  // Curved both ways: LSCM keeps angles (anisotropy near 1, measured 1.066) but not
  // areas (sigma measured in [0.92, 1.09]); genus 1, so some regions are cut.
  EXPECT_LT(st.anisotropyMax, 1.1);
  EXPECT_GT(st.sigmaMin, 0.85);
  EXPECT_LT(st.sigmaMax, 1.15);
}

TEST(MeshUv, StretchOfKnownMaps) {
  // A plane of side 2 with UVs (u, v) = ((x + 1) / 2, (y + 1) / 8): σ = 1/2 and 1/8 before
  // the mean scale sqrt(1/16) = 1/4, so 2 and 1/2 after it, anisotropy 4 everywhere.
  const testing_mesh::Soup s = testing_mesh::gridPlane(4, 4);
  Mesh m;
  for (size_t i = 0; i < s.p.size() / 3; ++i) {
    m.vertices.insert(m.vertices.end(), {s.p[3 * i], s.p[3 * i + 1], s.p[3 * i + 2], 0, 0, 1, 1, 0,
                                         0, 1, s.uv[2 * i], s.uv[2 * i + 1] / 4});
  }
  m.indices = s.idx;
  const render::UvStretch st = render::uvStretch(m, 1.25);
  EXPECT_NEAR(st.scale, 0.25, 1e-6);
  EXPECT_NEAR(st.sigmaMax, 2, 1e-5);
  EXPECT_NEAR(st.sigmaMin, 0.5, 1e-5);
  EXPECT_NEAR(st.anisotropyP50, 4, 1e-4);
  EXPECT_NEAR(st.anisotropyMax, 4, 1e-4);
  EXPECT_NEAR(st.areaAboveThreshold, 1, 1e-12);
  EXPECT_EQ(st.trianglesAboveThreshold, 32u);
}

TEST(MeshUv, ZeroAreaUvChartIsRefused) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("mdfbake-test-uv-" + std::to_string(::getpid()));
  fs::create_directories(d);
  // Two separate squares; the second's UVs all one point (a chart collapsed by an exporter).
  testing_mesh::Soup a = testing_mesh::gridPlane(2, 2), b = testing_mesh::gridPlane(2, 2, 1);
  for (size_t i = 0; i < b.uv.size(); ++i) b.uv[i] = 0.5f;
  testing_mesh::Soup both = a;
  const uint32_t base = uint32_t(a.p.size() / 3);
  both.p.insert(both.p.end(), b.p.begin(), b.p.end());
  both.n.insert(both.n.end(), b.n.begin(), b.n.end());
  both.uv.insert(both.uv.end(), b.uv.begin(), b.uv.end());
  for (uint32_t i : b.idx) both.idx.push_back(base + i);
  testing_mesh::writeObj(d / "collapsed.obj", {{"c", both}});
  // A chart squashed to a line (every v equal) is as bad.
  testing_mesh::Soup line = a;
  for (size_t i = 1; i < line.uv.size(); i += 2) line.uv[i] = 0.25f;
  testing_mesh::writeObj(d / "line.obj", {{"l", line}});
  for (const char* file : {"collapsed.obj", "line.obj"}) {
    try {
      render::loadMeshFile(d / file);
      ADD_FAILURE() << file << " was read";
    } catch (const render::MeshFileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find((d / file).string()), std::string::npos) << what;
      EXPECT_NE(what.find("zero UV area"), std::string::npos) << what;
      EXPECT_NE(what.find(std::string(file) == "line.obj" ? "1 of its 1 UV chart"
                                                          : "1 of its 2 UV chart"),
                std::string::npos)
          << what;
    }
  }
  // The good square alone reads.
  testing_mesh::writeObj(d / "good.obj", {{"g", a}});
  EXPECT_NO_THROW(render::loadMeshFile(d / "good.obj"));
  fs::remove_all(d);
}

}  // namespace
