// The stretch of a mesh's UVs (mesh_uv.h, MATH.md section 14): the singular values of
// each triangle's Jacobian from the surface to UV.
#include "geom/mesh_uv.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace render {

namespace {

using Vec3d = glm::dvec3;
Vec3d sub(const float* a, const float* b) {
  return Vec3d(a[0], a[1], a[2]) - Vec3d(b[0], b[1], b[2]);
}

// One triangle's Jacobian J (2 × 2, surface to UV) in an orthonormal frame of its plane,
// and its surface area: J [q₁ q₂] = [d₁ d₂] with q the edges in the frame, d in UV.
struct TriangleMap {
  double j[2][2];
  double area;    // scene units²
  double uvArea;  // signed: > 0 where (u, v) turn as the triangle does seen from its front
};

TriangleMap triangleMap(const float* p0, const float* p1, const float* p2, const float* t0,
                        const float* t1, const float* t2) {
  const Vec3d e1 = sub(p1, p0), e2 = sub(p2, p0);
  const double l1 = glm::length(e1);
  const Vec3d x = e1 / l1;
  const double a = glm::dot(e2, x);
  const double b = glm::length(e2 - a * x);
  // q₁ = (l1, 0), q₂ = (a, b); Q⁻¹ = [[1/l1, -a/(l1 b)], [0, 1/b]].
  const double d1u = double(t1[0]) - t0[0], d1v = double(t1[1]) - t0[1];
  const double d2u = double(t2[0]) - t0[0], d2v = double(t2[1]) - t0[1];
  TriangleMap m;
  m.j[0][0] = d1u / l1;
  m.j[1][0] = d1v / l1;
  m.j[0][1] = (d2u - a * d1u / l1) / b;
  m.j[1][1] = (d2v - a * d1v / l1) / b;
  m.area = 0.5 * l1 * b;
  m.uvArea = 0.5 * (d1u * d2v - d2u * d1v);
  return m;
}

// Singular values σ₁ ≥ σ₂ of a 2 × 2 matrix, in closed form (MATH.md section 14).
void singularValues(const double j[2][2], double& s1, double& s2) {
  const double e = 0.5 * (j[0][0] + j[1][1]), f = 0.5 * (j[0][0] - j[1][1]);
  const double g = 0.5 * (j[1][0] + j[0][1]), h = 0.5 * (j[1][0] - j[0][1]);
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  s1 = q + r;
  s2 = std::abs(q - r);
}

}  // namespace

UvStretch uvStretch(const Mesh& mesh, double threshold) {
  constexpr int F = Mesh::kFloatsPerVertex;
  UvStretch st;
  st.threshold = threshold;
  const size_t nf = mesh.indices.size() / 3;
  if (nf == 0) return st;
  std::vector<TriangleMap> maps(nf);
  double positive = 0, negative = 0;
  for (size_t f = 0; f < nf; ++f) {
    const float* v[3];
    for (int k = 0; k < 3; ++k) v[k] = &mesh.vertices[size_t(mesh.indices[3 * f + size_t(k)]) * F];
    maps[f] = triangleMap(v[0], v[1], v[2], v[0] + Mesh::kUv, v[1] + Mesh::kUv, v[2] + Mesh::kUv);
    st.area += maps[f].area;
    st.uvArea += std::abs(maps[f].uvArea);
    (maps[f].uvArea >= 0 ? positive : negative) += std::abs(maps[f].uvArea);
  }
  st.scale = st.area > 0 ? std::sqrt(st.uvArea / st.area) : 0;
  const bool majorityPositive = positive >= negative;
  struct Weighted {
    double anisotropy, area;
  };
  std::vector<Weighted> w(nf);
  st.sigmaMin = INFINITY;
  st.sigmaMax = 0;
  st.anisotropyMax = 1;
  double above = 0;
  for (size_t f = 0; f < nf; ++f) {
    double s1, s2;
    singularValues(maps[f].j, s1, s2);
    if (st.scale > 0) {
      s1 /= st.scale;
      s2 /= st.scale;
    }
    st.sigmaMin = std::min(st.sigmaMin, s2);
    st.sigmaMax = std::max(st.sigmaMax, s1);
    const double an = s2 > 0 ? s1 / s2 : INFINITY;
    st.anisotropyMax = std::max(st.anisotropyMax, an);
    if (maps[f].uvArea == 0)
      ++st.zeroUvTriangles;
    else if ((maps[f].uvArea > 0) != majorityPositive)
      ++st.flippedTriangles;
    if (an > threshold) {
      above += maps[f].area;
      ++st.trianglesAboveThreshold;
    }
    w[f] = {an, maps[f].area};
  }
  st.areaAboveThreshold = st.area > 0 ? above / st.area : 0;
  std::sort(w.begin(), w.end(),
            [](const Weighted& a, const Weighted& b) { return a.anisotropy < b.anisotropy; });
  // Area-weighted quantiles: the anisotropy below which that fraction of the area lies.
  const double qs[3] = {0.5, 0.9, 0.99};
  double* out[3] = {&st.anisotropyP50, &st.anisotropyP90, &st.anisotropyP99};
  double cum = 0;
  size_t k = 0;
  for (size_t i = 0; i < nf && k < 3; ++i) {
    cum += w[i].area;
    while (k < 3 && cum >= qs[k] * st.area) *out[k++] = w[i].anisotropy;
  }
  while (k < 3) *out[k++] = w.back().anisotropy;
  return st;
}

}  // namespace render
