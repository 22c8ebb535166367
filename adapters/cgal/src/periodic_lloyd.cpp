// Lloyd relaxation (Lloyd 1982) on the flat torus with CGAL's
// Periodic_2_Delaunay_triangulation_2 (Kruithof, CGAL manual "2D Periodic
// Triangulations"). The Voronoi cell of a vertex a is assembled from its incident
// Delaunay triangles (a, b, c) with circumcentre o: the cell's part in such a triangle
// is the quadrilateral (a, m_ab, o, m_ca), m the edge midpoints, taken with its sign (o
// may lie outside an obtuse triangle; the signed parts still add up to the cell).
#include "cgal/periodic_lloyd.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_2_Delaunay_triangulation_2.h>
#include <CGAL/Periodic_2_Delaunay_triangulation_traits_2.h>
#include <CGAL/Periodic_2_triangulation_face_base_2.h>
#include <CGAL/Periodic_2_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_data_structure_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace render {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Periodic_2_Delaunay_triangulation_traits_2<Kernel>;
using VertexBase = CGAL::Periodic_2_triangulation_vertex_base_2<Traits>;
using Vertex = CGAL::Triangulation_vertex_base_with_info_2<size_t, Traits, VertexBase>;
using Face = CGAL::Periodic_2_triangulation_face_base_2<Traits>;
using Tds = CGAL::Triangulation_data_structure_2<Vertex, Face>;
using Triangulation = CGAL::Periodic_2_Delaunay_triangulation_2<Traits, Tds>;
using Point = Triangulation::Point;

double wrap01(double x) {
  x -= std::floor(x);
  return x < 1 ? x : 0.0;  // x - floor(x) rounds to 1 for tiny negative x
}

// One Lloyd step. Returns false when the triangulation could not be built (fewer than
// two distinct points): the points are then unchanged.
bool lloydStep(std::vector<TorusPoint>& points) {
  Triangulation t(Triangulation::Iso_rectangle(0, 0, 1, 1));
  std::vector<std::pair<Point, size_t>> input(points.size());
  for (size_t i = 0; i < points.size(); ++i) input[i] = {Point(points[i][0], points[i][1]), i};
  // is_large_point_set: start from CGAL's dummy points (no random shuffle).
  t.insert(input.begin(), input.end(), true);
  if (t.number_of_vertices() < 2) return false;

  // Per point: signed area and first moment of its cell, relative to the point.
  std::vector<double> area(points.size(), 0.0), mx(points.size(), 0.0), my(points.size(), 0.0);
  // In the 9-sheeted covering CGAL keeps while the set is too sparse, every periodic
  // triangle is stored 9 times: each copy adds the same geometry, so the centroids
  // (moment / area) are unchanged.
  for (auto f = t.faces_begin(); f != t.faces_end(); ++f) {
    Point p[3];
    size_t id[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = t.point(f, k);  // with the face's offset: a true triangle of the plane
      id[k] = t.get_original_vertex(f->vertex(k))->info();
    }
    const Point o = CGAL::circumcenter(p[0], p[1], p[2]);
    for (int k = 0; k < 3; ++k) {
      const Point& a = p[k];
      const Point& b = p[(k + 1) % 3];
      const Point& c = p[(k + 2) % 3];
      const double ox = o.x() - a.x(), oy = o.y() - a.y();
      const double bx = 0.5 * (b.x() - a.x()), by = 0.5 * (b.y() - a.y());  // m_ab - a
      const double cx = 0.5 * (c.x() - a.x()), cy = 0.5 * (c.y() - a.y());  // m_ca - a
      // Triangles (a, m_ab, o) and (a, o, m_ca): signed areas and centroids.
      const double a1 = 0.5 * (bx * oy - by * ox), a2 = 0.5 * (ox * cy - oy * cx);
      area[id[k]] += a1 + a2;
      mx[id[k]] += a1 * (bx + ox) / 3 + a2 * (ox + cx) / 3;
      my[id[k]] += a1 * (by + oy) / 3 + a2 * (oy + cy) / 3;
    }
  }
  // Only vertices that are in the triangulation moved (a duplicate point has none).
  std::vector<char> present(points.size(), 0);
  for (auto v = t.vertices_begin(); v != t.vertices_end(); ++v)
    present[t.get_original_vertex(v)->info()] = 1;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!present[i] || !(area[i] > 0)) continue;
    points[i] = {wrap01(points[i][0] + mx[i] / area[i]), wrap01(points[i][1] + my[i] / area[i])};
  }
  return true;
}

}  // namespace

void relaxPeriodicLloyd(std::vector<TorusPoint>& points, int iterations,
                        const std::function<bool(double)>& progress) {
  for (auto& p : points) p = {wrap01(p[0]), wrap01(p[1])};
  for (int it = 0; it < iterations; ++it) {
    if (!lloydStep(points)) return;
    if (progress && !progress(double(it + 1) / double(iterations))) return;
  }
}

double normalisedNearestNeighbourDistance(const std::vector<TorusPoint>& points) {
  const size_t n = points.size();
  if (n < 2) return 0;
  // Cells of side about the mean spacing; the nearest neighbour is searched in growing
  // rings of cells until the ring is farther than the best distance found.
  const int g = std::max(1, int(std::sqrt(double(n) / 2)));
  std::vector<std::vector<size_t>> cells(size_t(g) * size_t(g));
  auto cellOf = [&](double x) { return std::min(g - 1, int(x * g)); };
  for (size_t i = 0; i < n; ++i)
    cells[size_t(cellOf(points[i][1]) * g + cellOf(points[i][0]))].push_back(i);
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const int cx = cellOf(points[i][0]), cy = cellOf(points[i][1]);
    double best = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring <= g; ++ring) {
      if (ring > 0 && (double(ring) - 1) / g > std::sqrt(best)) break;
      for (int dy = -ring; dy <= ring; ++dy)
        for (int dx = -ring; dx <= ring; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != ring) continue;
          const auto& cell = cells[size_t(((cy + dy) % g + g) % g * g + ((cx + dx) % g + g) % g)];
          for (size_t j : cell) {
            if (j == i) continue;
            double ddx = std::abs(points[j][0] - points[i][0]),
                   ddy = std::abs(points[j][1] - points[i][1]);
            ddx = std::min(ddx, 1 - ddx);
            ddy = std::min(ddy, 1 - ddy);
            best = std::min(best, ddx * ddx + ddy * ddy);
          }
        }
      if (2 * ring + 1 >= g) break;  // every cell visited
    }
    sum += std::sqrt(best);
  }
  const double hex = std::sqrt(2 / (std::sqrt(3.0) * double(n)));
  return sum / double(n) / hex;
}

}  // namespace render
