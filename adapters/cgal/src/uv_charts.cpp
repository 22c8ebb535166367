// UVs for a mesh without them (mesh_uv.h, MATH.md section 14): charts grown by normal
// cone and cut until each is a topological disc, each parameterized by least-squares
// conformal maps (B. Lévy, S. Petitjean, N. Ray, J. Maillot, "Least squares conformal maps
// for automatic texture atlas generation", SIGGRAPH 2002) through CGAL's
// Surface_mesh_parameterization::LSCM_parameterizer_3 (Saboret, Alliez, Lévy, Rouxel-Labbé,
// CGAL manual "Triangulated Surface Mesh Parameterization"), then shelf-packed into [0,1]².
// Every CGAL call of the mesh code is in this file.
#include "cgal/uv_charts.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <deque>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace render {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using ChartMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace SMP = CGAL::Surface_mesh_parameterization;

constexpr int F = Mesh::kFloatsPerVertex;
constexpr uint32_t kNone = ~0u;

struct V3 {
  double x, y, z;
};
V3 operator-(const V3& a, const V3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dot(const V3& a, const V3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

// Vertex ids welded by exact position (-0 is 0): the surface's connectivity, whatever
// normals split the vertices.
std::vector<uint32_t> weld(const Mesh& m, uint32_t& count) {
  struct Hash {
    size_t operator()(const std::array<uint32_t, 3>& k) const {
      return size_t(k[0]) * 0x9E3779B97F4A7C15ull ^ size_t(k[1]) * 0xC2B2AE3D27D4EB4Full ^
             size_t(k[2]);
    }
  };
  std::unordered_map<std::array<uint32_t, 3>, uint32_t, Hash> id;
  id.reserve(m.vertexCount());
  std::vector<uint32_t> out(m.vertexCount());
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    std::array<uint32_t, 3> k;
    std::memcpy(k.data(), &m.vertices[i * F + Mesh::kPosition], 12);
    for (uint32_t& c : k)
      if (c == 0x80000000u) c = 0;
    out[i] = id.try_emplace(k, uint32_t(id.size())).first->second;
  }
  count = uint32_t(id.size());
  return out;
}

// The surface: welded corners, face normals and areas, and across each edge the face on
// its other side (kNone on a border or where the edge is not shared by exactly two
// consistently oriented faces).
struct Surface {
  std::vector<uint32_t> corner;  // 3 per face, welded ids
  std::vector<V3> point;         // per welded id
  std::vector<V3> normal;        // per face, unit
  std::vector<double> area;      // per face
  std::vector<uint32_t> across;  // 3 per face: the neighbour across edge (k, k+1)
  size_t faces() const { return area.size(); }
};

Surface surfaceOf(const Mesh& m) {
  Surface s;
  uint32_t nw = 0;
  const std::vector<uint32_t> w = weld(m, nw);
  const size_t nf = m.indices.size() / 3;
  s.corner.resize(3 * nf);
  s.point.resize(nw);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const float* p = &m.vertices[i * F + Mesh::kPosition];
    s.point[w[i]] = {p[0], p[1], p[2]};
  }
  s.normal.resize(nf);
  s.area.resize(nf);
  for (size_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) s.corner[3 * f + size_t(k)] = w[m.indices[3 * f + size_t(k)]];
    const V3 a = s.point[s.corner[3 * f]], b = s.point[s.corner[3 * f + 1]],
             c = s.point[s.corner[3 * f + 2]];
    const V3 n = cross(b - a, c - a);
    const double len = std::sqrt(dot(n, n));
    s.area[f] = 0.5 * len;
    s.normal[f] = len > 0 ? V3{n.x / len, n.y / len, n.z / len} : V3{0, 0, 0};
  }
  // Directed edges sorted by their undirected key: two faces share an edge when its key
  // appears exactly twice, once in each direction.
  struct Edge {
    uint64_t key;
    uint32_t halfedge;  // 3 f + k
    bool forward;       // corner k < corner k+1
  };
  std::vector<Edge> edges(3 * nf);
  for (size_t h = 0; h < 3 * nf; ++h) {
    const uint32_t a = s.corner[h], b = s.corner[h - h % 3 + (h % 3 + 1) % 3];
    edges[h] = {(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(h), a < b};
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.key < y.key; });
  s.across.assign(3 * nf, kNone);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2 && edges[i].forward != edges[i + 1].forward &&
        edges[i].key >> 32 != uint32_t(edges[i].key)) {
      s.across[edges[i].halfedge] = edges[i + 1].halfedge / 3;
      s.across[edges[i + 1].halfedge] = edges[i].halfedge / 3;
    }
    i = j;
  }
  return s;
}

// Step 1: region growing. Faces join their neighbour's chart while their normal is within
// the cone about the chart's first face's normal.
std::vector<uint32_t> growCharts(const Surface& s, double coneDeg, uint32_t& charts) {
  const double cosCone = std::cos(coneDeg * std::numbers::pi / 180);
  std::vector<uint32_t> chart(s.faces(), kNone);
  charts = 0;
  std::deque<uint32_t> queue;
  for (uint32_t seed = 0; seed < s.faces(); ++seed) {
    if (chart[seed] != kNone) continue;
    const V3 axis = s.normal[seed];
    chart[seed] = charts;
    queue.push_back(seed);
    while (!queue.empty()) {
      const uint32_t f = queue.front();
      queue.pop_front();
      for (int k = 0; k < 3; ++k) {
        const uint32_t g = s.across[3 * size_t(f) + size_t(k)];
        if (g != kNone && chart[g] == kNone && dot(s.normal[g], axis) >= cosCone) {
          chart[g] = charts;
          queue.push_back(g);
        }
      }
    }
    ++charts;
  }
  return chart;
}

// A chart as a CGAL surface mesh over its welded vertices; `local` maps welded ids to its
// vertices. Returns false where CGAL refuses a face (a vertex where the chart touches
// itself) or the chart is not a disc: Euler characteristic V - E + F = 1, one border loop.
bool buildChart(const Surface& s, const std::vector<uint32_t>& faces, ChartMesh& cm,
                std::unordered_map<uint32_t, ChartMesh::Vertex_index>& local) {
  cm.clear();
  local.clear();
  for (uint32_t f : faces)
    for (int k = 0; k < 3; ++k) {
      const uint32_t w = s.corner[3 * size_t(f) + size_t(k)];
      if (!local.count(w)) {
        const V3& p = s.point[w];
        local.emplace(w, cm.add_vertex(Kernel::Point_3(p.x, p.y, p.z)));
      }
    }
  for (uint32_t f : faces) {
    const ChartMesh::Face_index fi =
        cm.add_face(local[s.corner[3 * size_t(f)]], local[s.corner[3 * size_t(f) + 1]],
                    local[s.corner[3 * size_t(f) + 2]]);
    if (fi == ChartMesh::null_face()) return false;
  }
  const long euler =
      long(cm.number_of_vertices()) - long(cm.number_of_edges()) + long(cm.number_of_faces());
  if (euler != 1) return false;
  size_t loops = 0, borderHalfedges = 0;
  std::vector<bool> seen(cm.number_of_halfedges(), false);
  for (ChartMesh::Halfedge_index h : cm.halfedges()) {
    if (!cm.is_border(h)) continue;
    ++borderHalfedges;
    if (seen[size_t(h)]) continue;
    ++loops;
    ChartMesh::Halfedge_index g = h;
    size_t guard = 0;
    do {
      seen[size_t(g)] = true;
      g = cm.next(g);
    } while (g != h && ++guard <= cm.number_of_halfedges());
  }
  // One loop through distinct vertices: as many border halfedges as border vertices.
  size_t borderVertices = 0;
  for (ChartMesh::Vertex_index v : cm.vertices())
    if (cm.is_border(v, false)) ++borderVertices;
  return loops == 1 && borderHalfedges == borderVertices;
}

// Cuts a chart that is not a disc in two: faces go to the nearer (in face steps) of its
// first face and the face farthest from it.
void splitChart(const Surface& s, const std::vector<uint32_t>& faces, std::vector<uint32_t>& a,
                std::vector<uint32_t>& b) {
  std::unordered_map<uint32_t, uint32_t> label;  // face -> 0 or 1, by multi-source BFS
  for (uint32_t f : faces) label[f] = kNone;
  auto bfs = [&](std::deque<uint32_t> queue) {
    uint32_t last = queue.back();
    while (!queue.empty()) {
      const uint32_t f = queue.front();
      queue.pop_front();
      last = f;
      for (int k = 0; k < 3; ++k) {
        const uint32_t g = s.across[3 * size_t(f) + size_t(k)];
        auto it = g == kNone ? label.end() : label.find(g);
        if (it != label.end() && it->second == kNone) {
          it->second = label[f];
          queue.push_back(g);
        }
      }
    }
    return last;
  };
  label[faces.front()] = 0;
  const uint32_t far = bfs({faces.front()});
  for (auto& [f, l] : label) l = kNone;
  label[faces.front()] = 0;
  label[far] = 1;
  bfs({faces.front(), far});
  for (uint32_t f : faces) (label[f] == 1 ? b : a).push_back(f);
  // Where one side is empty (the BFS reached no other face), the halves of the face list:
  // either way both parts are smaller, so that the cutting ends.
  if (a.empty() || b.empty()) {
    a.assign(faces.begin(), faces.begin() + std::ptrdiff_t(faces.size() / 2));
    b.assign(faces.begin() + std::ptrdiff_t(faces.size() / 2), faces.end());
  }
}

struct ChartUv {
  std::vector<uint32_t> faces;
  std::unordered_map<uint32_t, std::array<double, 2>> uv;  // welded id -> (u, v)
  double lo[2], hi[2];                                     // bounds after scaling and turning
  double x = 0, y = 0;                                     // its place in the packing
};

// Step 3: LSCM of a disc chart, scaled so that its UV area is its surface area (one texel
// density for all charts), mirrored where LSCM turned it, turned onto its principal axes.
bool parameterizeChart(const Surface& s, ChartUv& c, ChartMesh& cm,
                       std::unordered_map<uint32_t, ChartMesh::Vertex_index>& local) {
  if (!buildChart(s, c.faces, cm, local)) return false;
  ChartMesh::Halfedge_index border;
  for (ChartMesh::Halfedge_index h : cm.halfedges())
    if (cm.is_border(h)) {
      border = h;
      break;
    }
  auto uvmap = cm.add_property_map<ChartMesh::Vertex_index, Kernel::Point_2>("v:uv").first;
  SMP::LSCM_parameterizer_3<ChartMesh> lscm;
  if (SMP::parameterize(cm, lscm, border, uvmap) != SMP::OK) return false;
  double area3 = 0, areaUv = 0, positive = 0, negative = 0;
  for (uint32_t f : c.faces) {
    const Kernel::Point_2 a = uvmap[local[s.corner[3 * size_t(f)]]],
                          b = uvmap[local[s.corner[3 * size_t(f) + 1]]],
                          d = uvmap[local[s.corner[3 * size_t(f) + 2]]];
    const double t = 0.5 * ((b.x() - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (b.y() - a.y()));
    areaUv += t;
    (t > 0 ? positive : negative) += 1;
    area3 += s.area[f];
  }
  if (!(std::abs(areaUv) > 0) || !std::isfinite(areaUv)) return false;
  // LSCM is not guaranteed to be one-to-one: a chart with a folded (or flat) triangle is
  // cut further (MATH.md section 14, step 3).
  if (c.faces.size() > 1 && (areaUv > 0 ? negative : positive) > 0) return false;
  const double k = std::sqrt(area3 / std::abs(areaUv)), mirror = areaUv < 0 ? -1 : 1;
  // Principal axes of the vertices (the covariance's eigenvectors): the longer along u.
  double mx = 0, my = 0;
  for (const auto& [w, v] : local) {
    mx += uvmap[v].x();
    my += uvmap[v].y();
  }
  mx /= double(local.size());
  my /= double(local.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& [w, v] : local) {
    const double x = uvmap[v].x() - mx, y = uvmap[v].y() - my;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
  }
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy), ct = std::cos(theta),
               st = std::sin(theta);
  c.lo[0] = c.lo[1] = INFINITY;
  c.hi[0] = c.hi[1] = -INFINITY;
  for (const auto& [w, v] : local) {
    const double x = uvmap[v].x() - mx, y = uvmap[v].y() - my;
    const std::array<double, 2> q{k * mirror * (ct * x + st * y), k * (-st * x + ct * y)};
    c.uv[w] = q;
    for (int a = 0; a < 2; ++a) {
      c.lo[a] = std::min(c.lo[a], q[size_t(a)]);
      c.hi[a] = std::max(c.hi[a], q[size_t(a)]);
    }
  }
  return true;
}

// Step 4: shelf packing of the charts' boxes, tallest first, rows of width 1, at the
// largest scale that fits [0,1]² with `margin` around each box.
double pack(std::vector<ChartUv>& charts, double margin) {
  std::vector<size_t> order(charts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto height = [&](size_t i) { return charts[i].hi[1] - charts[i].lo[1]; };
  auto width = [&](size_t i) { return charts[i].hi[0] - charts[i].lo[0]; };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return height(a) > height(b); });
  // Places the boxes at `scale`; the height used, or INFINITY where a box is wider than a row.
  auto place = [&](double scale, bool write) {
    double x = margin, y = margin, rowHeight = 0;
    for (size_t i : order) {
      const double w = scale * width(i), h = scale * height(i);
      if (w + 2 * margin > 1) return double(INFINITY);
      if (x + w + margin > 1) {
        x = margin;
        y += rowHeight + margin;
        rowHeight = 0;
      }
      if (write) {
        charts[i].x = x;
        charts[i].y = y;
      }
      x += w + margin;
      rowHeight = std::max(rowHeight, h);
    }
    return y + rowHeight + margin;
  };
  double area = 0;
  for (size_t i = 0; i < charts.size(); ++i) area += width(i) * height(i);
  double lo = 0, hi = 1 / std::sqrt(area);  // no packing fits above the boxes' total area
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (place(mid, false) <= 1 ? lo : hi) = mid;
  }
  place(lo, true);
  return lo;
}

}  // namespace

UvCharts generateUvs(Mesh& mesh, const UvOptions& opts) {
  if (mesh.indices.size() < 3) throw std::invalid_argument("generateUvs: a mesh without faces");
  const Surface s = surfaceOf(mesh);
  UvCharts out;
  uint32_t grown = 0;
  const std::vector<uint32_t> chartOf = growCharts(s, opts.chartConeDeg, grown);
  std::vector<std::vector<uint32_t>> pending(grown);
  for (uint32_t f = 0; f < s.faces(); ++f) pending[chartOf[f]].push_back(f);
  // Step 2: each region is parameterized when it is a disc, else cut in two and retried.
  std::vector<ChartUv> charts;
  ChartMesh cm;
  std::unordered_map<uint32_t, ChartMesh::Vertex_index> local;
  while (!pending.empty()) {
    ChartUv c;
    c.faces = std::move(pending.back());
    pending.pop_back();
    if (parameterizeChart(s, c, cm, local)) {
      charts.push_back(std::move(c));
      continue;
    }
    if (c.faces.size() == 1)
      throw std::invalid_argument("generateUvs: a triangle that LSCM cannot map (zero area)");
    std::vector<uint32_t> a, b;
    splitChart(s, c.faces, a, b);
    pending.push_back(std::move(a));
    pending.push_back(std::move(b));
    ++out.splitCharts;
  }
  out.scale = pack(charts, opts.margin);
  out.charts = charts.size();

  // Vertices: one per (chart, vertex of the mesh); the face keeps its corners' normals.
  const size_t nv = mesh.vertexCount();
  std::vector<uint32_t> faceChart(s.faces());
  for (uint32_t i = 0; i < charts.size(); ++i)
    for (uint32_t f : charts[i].faces) faceChart[f] = i;
  std::unordered_map<uint64_t, uint32_t> copyOf;
  copyOf.reserve(nv);
  std::vector<float> vertices;
  vertices.reserve(mesh.vertices.size() + mesh.vertices.size() / 8);
  std::vector<uint32_t> indices(mesh.indices.size());
  for (size_t h = 0; h < mesh.indices.size(); ++h) {
    const uint32_t v = mesh.indices[h], ci = faceChart[h / 3];
    const auto [it, added] =
        copyOf.try_emplace((uint64_t(ci) << 32) | v, uint32_t(vertices.size() / F));
    if (added) {
      const ChartUv& c = charts[ci];
      const std::array<double, 2>& q = c.uv.at(s.corner[h]);
      vertices.insert(vertices.end(), mesh.vertices.begin() + std::ptrdiff_t(size_t(v) * F),
                      mesh.vertices.begin() + std::ptrdiff_t(size_t(v) * F + F));
      float* o = &vertices[vertices.size() - F];
      o[Mesh::kUv] = float(c.x + out.scale * (q[0] - c.lo[0]));
      o[Mesh::kUv + 1] = float(c.y + out.scale * (q[1] - c.lo[1]));
    }
    indices[h] = it->second;
  }
  out.addedVertices = vertices.size() / F - std::min(vertices.size() / F, nv);
  mesh.vertices = std::move(vertices);
  mesh.indices = std::move(indices);
  return out;
}

}  // namespace render
