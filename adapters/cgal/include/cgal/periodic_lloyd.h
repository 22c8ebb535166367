// Lloyd relaxation on the flat torus, through CGAL's Periodic_2_Delaunay_triangulation_2:
// the one place mdfbake uses CGAL for point sets (blue-noise pit placement,
// libscratch/generate.h). The triangulation is periodic, so the relaxed set tiles
// without a seam by construction.
#pragma once

#include <array>
#include <functional>
#include <vector>

namespace render {

// Points of the unit torus [0, 1)², x and y.
using TorusPoint = std::array<double, 2>;

// Runs `iterations` Lloyd steps: each moves every point to the centroid of its Voronoi
// cell on the torus (the cells of the periodic Delaunay triangulation's dual), wrapped
// back into [0, 1)². Deterministic: the same input gives the same output (the Voronoi
// diagram does not depend on insertion order; the arithmetic runs in a fixed order).
// Points that coincide with an earlier one are left where they are. `progress`, when
// set, is called after each iteration with the share done and cancels by returning
// false (the points are then those of the last finished iteration).
void relaxPeriodicLloyd(std::vector<TorusPoint>& points, int iterations,
                        const std::function<bool(double)>& progress = {});

// Mean distance of each point to its nearest neighbour on the torus, divided by that of a
// perfect hexagonal packing of as many points (sqrt(2 / (sqrt(3) N))): about 0.47 for
// uniform random points, rising towards 1 as Lloyd relaxes them. Brute force over a
// periodic grid of cells: a diagnostic for tests and reports.
double normalisedNearestNeighbourDistance(const std::vector<TorusPoint>& points);

}  // namespace render
