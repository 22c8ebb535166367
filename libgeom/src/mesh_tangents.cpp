// MikkTSpace tangents (mesh_tangents.h), written from the algorithm of MATH.md section 12.
#include "geom/mesh_tangents.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace render {

namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator*(double s, V3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// a made orthogonal to the unit n, then unit; zero where nothing is left.
V3 unitInPlane(V3 a, V3 n) {
  const V3 p = a - dot(a, n) * n;
  const double len = std::sqrt(dot(p, p));
  return len > 1e-30 ? (1 / len) * p : V3{};
}

constexpr int F = Mesh::kFloatsPerVertex;

}  // namespace

TangentStats generateTangents(Mesh& mesh) {
  TangentStats stats;
  const size_t nv = mesh.vertexCount(), nf = mesh.indices.size() / 3;
  auto pos = [&](uint32_t i) {
    const float* v = &mesh.vertices[size_t(i) * F + Mesh::kPosition];
    return V3{v[0], v[1], v[2]};
  };
  auto nrm = [&](uint32_t i) {
    const float* v = &mesh.vertices[size_t(i) * F + Mesh::kNormal];
    return V3{v[0], v[1], v[2]};
  };
  auto uv = [&](uint32_t i) {
    const float* v = &mesh.vertices[size_t(i) * F + Mesh::kUv];
    return std::array<double, 2>{v[0], v[1]};
  };

  // Per face: the unit tangent dP/du of the flat triangle and its UV orientation.
  std::vector<V3> faceTangent(nf);
  std::vector<int8_t> faceSign(nf, 1);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* t = &mesh.indices[3 * f];
    const V3 e1 = pos(t[1]) - pos(t[0]), e2 = pos(t[2]) - pos(t[0]);
    const auto a = uv(t[0]), b = uv(t[1]), c = uv(t[2]);
    const double du1 = b[0] - a[0], dv1 = b[1] - a[1], du2 = c[0] - a[0], dv2 = c[1] - a[1];
    const double area = du1 * dv2 - du2 * dv1;  // twice the signed UV area
    if (area == 0 || !std::isfinite(area)) {
      ++stats.degenerateUvFaces;
      continue;
    }
    // dP/du = (e1 dv2 - e2 dv1) / area; only its direction is kept.
    const V3 tu = (1 / area) * (dv2 * e1 - dv1 * e2);
    const double len = std::sqrt(dot(tu, tu));
    faceTangent[f] = len > 0 ? (1 / len) * tu : V3{};
    faceSign[f] = area > 0 ? 1 : -1;
  }

  // Which vertices need a copy for the negative orientation: those with faces of both.
  std::vector<uint8_t> seen(nv, 0);  // bit 0: a positive face, bit 1: a negative face
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      seen[mesh.indices[3 * f + size_t(k)]] |= uint8_t(faceSign[f] > 0 ? 1 : 2);
  std::vector<uint32_t> negCopy(nv, UINT32_MAX);
  size_t next = nv;
  for (size_t i = 0; i < nv; ++i)
    if (seen[i] == 3) negCopy[i] = uint32_t(next++);
  stats.splitVertices = next - nv;
  mesh.vertices.resize(next * F);
  for (size_t i = 0; i < nv; ++i)
    if (negCopy[i] != UINT32_MAX)
      std::copy_n(&mesh.vertices[i * F], F, &mesh.vertices[size_t(negCopy[i]) * F]);
  for (size_t f = 0; f < nf; ++f)
    if (faceSign[f] < 0)
      for (int k = 0; k < 3; ++k) {
        uint32_t& i = mesh.indices[3 * f + size_t(k)];
        if (negCopy[i] != UINT32_MAX) i = negCopy[i];
      }

  // Per vertex: the face tangents made orthogonal to the vertex normal, weighted by the
  // face's angle at the vertex (measured in the plane orthogonal to the normal).
  std::vector<V3> sum(next);
  std::vector<int8_t> sign(next, 1);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* t = &mesh.indices[3 * f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = t[k];
      sign[i] = faceSign[f];
      if (faceTangent[f].x == 0 && faceTangent[f].y == 0 && faceTangent[f].z == 0) continue;
      const V3 n = nrm(i), p = pos(i);
      const V3 a = unitInPlane(pos(t[(k + 1) % 3]) - p, n),
               b = unitInPlane(pos(t[(k + 2) % 3]) - p, n);
      const double angle = std::acos(std::clamp(dot(a, b), -1.0, 1.0));
      sum[i] = sum[i] + angle * unitInPlane(faceTangent[f], n);
    }
  }
  for (size_t i = 0; i < next; ++i) {
    const V3 n = nrm(uint32_t(i));
    V3 t = unitInPlane(sum[i], n);
    if (dot(t, t) == 0) {
      // No face with a UV tangent here (all of zero UV area): any unit vector orthogonal to n.
      const V3 axis = std::abs(n.x) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
      t = unitInPlane(axis, n);
      if (dot(t, t) == 0) t = unitInPlane(cross(n, V3{0, 0, 1}), n);
    }
    float* v = &mesh.vertices[i * F];
    v[Mesh::kTangent] = float(t.x);
    v[Mesh::kTangent + 1] = float(t.y);
    v[Mesh::kTangent + 2] = float(t.z);
    v[Mesh::kSign] = float(sign[i]);
  }
  return stats;
}

}  // namespace render
