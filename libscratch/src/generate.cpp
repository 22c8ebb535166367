// Random pit sets (Kang 2010, section 2.4; MATH.md section 7): parameter ranges,
// orientation, counts by number or coverage, uniform or blue-noise placement.
#include "scratch/generate.h"
#include "message_number.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace scratch {

namespace {

constexpr double kPi = std::numbers::pi;

using detail::num;

// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from (seed, pit index, parameter): 53 random bits.
double uniform01(uint64_t seed, uint64_t index, unsigned parameter) {
  const uint64_t h = mix64(mix64(seed ^ 0x5ca7c4ed5eedull) ^ mix64(index * 16 + parameter));
  return double(h >> 11) * 0x1.0p-53;
}

enum Parameter : unsigned { kCx, kCy, kRadius, kDepth, kStretch, kAngle, kJitter };

void checkRange(const char* name, const Range& r) {
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi))
    throw std::invalid_argument(std::string(name) + ": not finite");
  if (r.lo > r.hi)
    throw std::invalid_argument(std::string(name) + " " + num(r.lo) + ":" + num(r.hi) +
                                ": the range is reversed");
  if (r.logUniform && !(r.lo > 0))
    throw std::invalid_argument(std::string(name) + ": a log-uniform range needs lo > 0");
}

// E[X] and E[X²] of a range.
double mean(const Range& r) {
  if (r.isFixed()) return r.lo;
  if (r.logUniform) return (r.hi - r.lo) / std::log(r.hi / r.lo);
  return 0.5 * (r.lo + r.hi);
}
double meanSquare(const Range& r) {
  if (r.isFixed()) return r.lo * r.lo;
  if (r.logUniform) return (r.hi * r.hi - r.lo * r.lo) / (2 * std::log(r.hi / r.lo));
  return (r.hi * r.hi * r.hi - r.lo * r.lo * r.lo) / (3 * (r.hi - r.lo));
}

std::vector<Pit> firstPits(const PitDistribution& d, uint64_t seed, uint64_t n) {
  std::vector<Pit> pits(n);
  for (uint64_t i = 0; i < n; ++i) pits[i] = drawPit(d, seed, i);
  return pits;
}

void relaxInPlace(std::vector<Pit>& pits, const Relaxation& relax) {
  if (!relax) throw std::invalid_argument("blue-noise placement needs a relaxation");
  std::vector<Vec2> centres(pits.size());
  for (size_t i = 0; i < pits.size(); ++i) centres[i] = pits[i].centre;
  relax(centres);
  if (centres.size() != pits.size()) throw std::logic_error("relaxation changed the point count");
  for (size_t i = 0; i < pits.size(); ++i) {
    Vec2 c = centres[i];
    // Back into [0, 1)²: floor, and the one rounding case where x - floor(x) is 1.
    c.x -= std::floor(c.x);
    c.y -= std::floor(c.y);
    if (!(c.x < 1)) c.x = 0;
    if (!(c.y < 1)) c.y = 0;
    pits[i].centre = c;
  }
}

double measureCoverage(const std::vector<Pit>& pits, int side) {
  CoverageGrid grid(side);
  for (const Pit& p : pits) grid.add(PitShape(p));
  return grid.fraction();
}

}  // namespace

double Range::at(double u) const {
  if (isFixed()) return lo;
  const double v = logUniform ? lo * std::exp(u * std::log(hi / lo)) : lo + u * (hi - lo);
  return std::clamp(v, lo, hi);
}

void validateDistribution(const PitDistribution& d) {
  checkRange("radius", d.radius);
  checkRange("depth", d.depth);
  checkRange("stretch", d.stretch);
  checkRange("angle", d.angle);
  checkRange("jitter", d.jitter);
  if (!(d.radius.lo > 0))
    throw std::invalid_argument("radius " + num(d.radius.lo) + ": must be > 0");
  if (!(d.depth.lo > 0 && d.depth.hi <= 1))
    throw std::invalid_argument("depth ratio " + num(d.depth.lo) + ":" + num(d.depth.hi) +
                                ": must be in (0, 1]");
  if (!(d.stretch.lo >= 1))
    throw std::invalid_argument("stretch " + num(d.stretch.lo) + ": must be >= 1");
  if (!(d.stretch.hi * d.radius.hi < kMaxFootprint))
    throw std::invalid_argument("a pit must fit in half a tile: radius * stretch can reach " +
                                num(d.radius.hi) + " * " + num(d.stretch.hi) + " = " +
                                num(d.radius.hi * d.stretch.hi) + "; must be < 0.5");
}

Pit drawPit(const PitDistribution& d, uint64_t seed, uint64_t index) {
  Pit p;
  p.centre = {uniform01(seed, index, kCx), uniform01(seed, index, kCy)};
  p.radius = d.radius.at(uniform01(seed, index, kRadius));
  p.depth = d.depth.at(uniform01(seed, index, kDepth));
  p.stretch = d.stretch.at(uniform01(seed, index, kStretch));
  if (d.orientation == Orientation::Random)
    p.angle = kPi * uniform01(seed, index, kAngle);  // an ellipse repeats after π
  else
    p.angle =
        d.angle.at(uniform01(seed, index, kAngle)) + d.jitter.at(uniform01(seed, index, kJitter));
  return p;
}

double expectedArea(const PitDistribution& d) {
  return kPi * mean(d.stretch) * meanSquare(d.radius);
}

CoverageGrid::CoverageGrid(int side) : side_(side) {
  if (side < 1 || side > 16384)
    throw std::invalid_argument("coverage grid side must be in [1, 16384]");
  cells_.assign(size_t(side) * size_t(side), 0);
}

int64_t CoverageGrid::add(const PitShape& pit) {
  const double g = side_;
  // Cell centres (i + 0.5)/G inside the bounding box; i may leave [0, G): the box is
  // narrower than the tile, so no cell is visited twice.
  const int64_t i0 = int64_t(std::ceil((pit.centre.x - pit.halfExtent.x) * g - 0.5));
  const int64_t i1 = int64_t(std::floor((pit.centre.x + pit.halfExtent.x) * g - 0.5));
  const int64_t j0 = int64_t(std::ceil((pit.centre.y - pit.halfExtent.y) * g - 0.5));
  const int64_t j1 = int64_t(std::floor((pit.centre.y + pit.halfExtent.y) * g - 0.5));
  int64_t added = 0;
  for (int64_t j = j0; j <= j1; ++j) {
    const double wy = (double(j) + 0.5) / g - pit.centre.y;
    const int64_t row = ((j % side_) + side_) % side_;
    for (int64_t i = i0; i <= i1; ++i) {
      const Vec2 q = pit.q({(double(i) + 0.5) / g - pit.centre.x, wy});
      if (q.x * q.x + q.y * q.y >= 1) continue;
      uint8_t& cell = cells_[size_t(row * side_ + ((i % side_) + side_) % side_)];
      added += cell == 0;
      cell = 1;
    }
  }
  covered_ += added;
  return added;
}

std::vector<Pit> generatePits(const PitDistribution& d, const GenerateOptions& o,
                              GenerateReport* report) {
  validateDistribution(d);
  GenerateReport rep;
  auto tick = [&](double f) {
    if (o.progress && !o.progress(std::clamp(f, 0.0, 1.0))) throw Cancelled();
  };
  std::vector<Pit> pits;

  if (!o.coverage) {
    if (o.count > o.maxCount)
      throw std::invalid_argument("count " + std::to_string(o.count) + ": at most " +
                                  std::to_string(o.maxCount));
    pits = firstPits(d, o.seed, o.count);
    if (o.placement == Placement::BlueNoise && pits.size() > 1) {
      relaxInPlace(pits, o.relax);
      rep.relaxRounds = 1;
    }
    // Only reported here: a coarser grid is plenty (and ten times cheaper at 4096²).
    rep.coverage = measureCoverage(pits, std::min(o.coverageGrid, 1024));
  } else {
    const double c = *o.coverage;
    if (!(c > 0 && c <= 1))
      throw std::invalid_argument("coverage " + num(c) + ": a fraction of the tile, in (0, 1]");
    CoverageGrid probe(o.coverageGrid);
    const int64_t cells = probe.cells();
    const int64_t target = std::max<int64_t>(1, int64_t(std::ceil(c * double(cells) - 1e-9)));
    const auto tooMany = [&](double reached) {
      return std::invalid_argument("coverage " + num(c) + " needs more than " +
                                   std::to_string(o.maxCount) + " pits of this size (" +
                                   std::to_string(o.maxCount) + " carve " + num(reached) +
                                   "); use larger pits or a smaller coverage");
    };

    if (o.placement == Placement::Random) {
      // Pits one by one until the grid is carved enough: the smallest such N.
      uint64_t i = 0;
      while (probe.covered() < target) {
        if (i == o.maxCount) throw tooMany(probe.fraction());
        const Pit p = drawPit(d, o.seed, i++);
        probe.add(PitShape(p));
        pits.push_back(p);
        if ((i & 4095) == 0) tick(double(probe.covered()) / double(target));
      }
      rep.coverage = probe.fraction();
    } else {
      // N for the relaxed set: a secant search on g(N) = -log(1 - coverage(N)), which is
      // about linear in N (exactly N·(-log(1 - E[a])) in expectation for uniform
      // centres). Each trial relaxes its own set.
      const double floorUncovered = 0.5 / double(cells);
      const auto g = [&](double m) { return -std::log(std::max(1 - m, floorUncovered)); };
      const double gTarget = g(c);
      const double a = std::min(expectedArea(d), 0.5);
      uint64_t n = uint64_t(std::max(1.0, std::ceil(gTarget / -std::log1p(-a))));
      struct Trial {
        uint64_t n;
        double coverage;
      };
      std::vector<Trial> trials;
      std::vector<Pit> best;
      double bestError = 2;
      constexpr int kMaxRounds = 16;
      for (int round = 0; round < kMaxRounds; ++round) {
        if (n > o.maxCount) {
          if (!trials.empty() && trials.back().n == o.maxCount)
            throw tooMany(trials.back().coverage);
          n = o.maxCount;
        }
        std::vector<Pit> set = firstPits(d, o.seed, n);
        if (set.size() > 1) relaxInPlace(set, o.relax);
        ++rep.relaxRounds;
        const double m = measureCoverage(set, o.coverageGrid);
        trials.push_back({n, m});
        const bool reached = c < 1 ? std::abs(m - c) <= 0.005 : m >= 1;
        const double error = c < 1 ? std::abs(m - c) : (m >= 1 ? 0 : 1 - m);
        if (error < bestError || (c >= 1 && m >= 1 && n < best.size())) {
          bestError = error;
          best = std::move(set);
          rep.coverage = m;
        }
        tick(double(round + 1) / kMaxRounds);
        if (reached) break;
        // Next N: the secant through the last two trials (through the origin at first).
        double next;
        if (trials.size() == 1) {
          next = double(n) * gTarget / std::max(g(m), 1e-12);
        } else {
          const Trial& p = trials[trials.size() - 2];
          const double slope = (g(m) - g(p.coverage)) / (double(n) - double(p.n));
          next = slope > 0 ? double(n) + (gTarget - g(m)) / slope
                           : double(n) * gTarget / std::max(g(m), 1e-12);
        }
        if (c >= 1 && m < 1) next = std::max(next, double(n) * 1.05);  // coverage 1: overshoot
        next = std::clamp(next, double(n) / 4, double(n) * 4);
        uint64_t nn = uint64_t(std::max(1.0, std::round(next)));
        if (nn == n) nn = m < c ? n + 1 : std::max<uint64_t>(1, n - 1);
        n = nn;
      }
      if (c >= 1 && rep.coverage < 1) throw tooMany(rep.coverage);
      pits = std::move(best);
    }
  }
  rep.count = pits.size();
  if (report) *report = rep;
  return pits;
}

}  // namespace scratch
