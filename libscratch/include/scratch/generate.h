// Random pit sets: each parameter fixed or drawn from a range, orientation random or
// brushed, a count given directly or reached by coverage, placement uniform or blue
// noise. Kang 2010, section 2.4: pits moved, resized, made shallower and stretched;
// stretched in random directions they read as random scratches (figure 9 (c)), in one
// direction as brushed metal (figure 9 (d)).
//
// Reproducibility: pit i is drawn from its own counter-based stream (seed, i), so the
// first N pits are the same whatever the final count, on every platform (no
// std::*_distribution, whose algorithms the standard leaves open).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scratch/pits.h"

namespace scratch {

// A parameter: fixed (lo == hi) or drawn from [lo, hi], uniformly or log-uniformly
// (log-uniform needs lo > 0).
struct Range {
  double lo = 0, hi = 0;
  bool logUniform = false;

  static Range fixed(double v) { return {v, v, false}; }
  bool isFixed() const { return lo == hi; }
  // The value for a uniform number u in [0, 1).
  double at(double u) const;
};

enum class Orientation {
  Random,   // θ uniform in [0, π): random scratches (figure 9 (c))
  Brushed,  // θ = angle + jitter, both drawn from their ranges (figure 9 (d))
};

enum class Placement {
  Random,     // centres uniform on the tile
  BlueNoise,  // uniform, then relaxed (Lloyd iterations on the flat torus)
};

// Units as in pits.h: tile units and radians.
struct PitDistribution {
  Range radius = Range::fixed(0.02);
  Range depth = Range::fixed(1);
  Range stretch = Range::fixed(1);
  Orientation orientation = Orientation::Random;
  Range angle = Range::fixed(0);   // Brushed: the brushing direction
  Range jitter = Range::fixed(0);  // Brushed: added to the angle
};

// Throws std::invalid_argument naming the parameter and the numbers when a range is
// reversed or not finite, or when a pit could leave the allowed set: radius <= 0,
// depth outside (0, 1], stretch < 1, or the largest footprint max(s)·max(r) >= 0.5.
void validateDistribution(const PitDistribution& d);

// Pit `index` of the stream `seed`.
Pit drawPit(const PitDistribution& d, uint64_t seed, uint64_t index);

// E[π s r²] of the distribution (exact, from the ranges).
double expectedArea(const PitDistribution& d);

// Moves centres on the unit torus (a blue-noise relaxation) in place; may throw
// Cancelled. cgal/periodic_lloyd.h provides the CGAL one (Lloyd iterations).
using Relaxation = std::function<void(std::vector<Vec2>& centres)>;

// The fraction of a grid of G×G cell centres ((i + 0.5)/G, (j + 0.5)/G) that the pits
// carve: the coverage that counts by coverage aim at. Unbiased for pits of any size
// (a pit carves a given cell centre with probability equal to its area).
class CoverageGrid {
 public:
  explicit CoverageGrid(int side);
  // Marks the cell centres inside the pit's footprint (periodic); returns how many were
  // not carved before.
  int64_t add(const PitShape& pit);
  int64_t covered() const { return covered_; }
  int64_t cells() const { return int64_t(side_) * side_; }
  double fraction() const { return double(covered_) / double(cells()); }
  int side() const { return side_; }

 private:
  int side_;
  std::vector<uint8_t> cells_;
  int64_t covered_ = 0;
};

struct GenerateOptions {
  // Exactly one of count and coverage is used: coverage when set.
  uint64_t count = 500;
  std::optional<double> coverage;  // in (0, 1]
  Placement placement = Placement::Random;
  Relaxation relax;  // required for BlueNoise
  uint64_t seed = 1;
  int coverageGrid = 1024;         // G of the CoverageGrid
  uint64_t maxCount = 10'000'000;  // a coverage that needs more pits is refused
  // Called with a share done in [0, 1]; returning false cancels (generatePits then
  // throws Cancelled).
  std::function<bool(double)> progress;
};

struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

struct GenerateReport {
  uint64_t count = 0;
  double coverage = 0;  // measured on the CoverageGrid (by count: on at most 1024²)
  int relaxRounds = 0;  // relaxations run (BlueNoise with a coverage: one per trial count)
};

// The pit set. By count: pits 0..count-1 of the stream, then relaxed (BlueNoise).
// By coverage with Random placement: the smallest N whose pits carve at least the
// coverage (pits added one by one). With BlueNoise placement: N is searched (secant on
// -log(1 - coverage), a few relaxations) until the relaxed set carves the coverage
// within 0.5% (or reaches it, for coverage 1). Throws std::invalid_argument (bad
// distribution, or a coverage that needs more than maxCount pits) or Cancelled.
std::vector<Pit> generatePits(const PitDistribution& d, const GenerateOptions& o,
                              GenerateReport* report = nullptr);

}  // namespace scratch
