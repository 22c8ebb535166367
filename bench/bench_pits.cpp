// Pit-map generation (libscratch): 4096² with 10 000 pits at 4×4
// sub-samples in at most 2 s on the 2 cores, the file excluded. Results:
// docs/benchmarks.md, section "pits".
//
// The pits are those of bench_pits_distribution() below: radius 0.001 to 0.008 of the
// tile (4 to 33 texels at 4096², log-uniform), depth ratio 0.2 to 1, stretch 1 to 3,
// random orientation: 10 000 of them carve about 60% of the tile.
//
// Families (wall-clock time, UseRealTime; items = texels):
//   field/<side>/<pits>/threads:<n>   rasterize() of the normal map alone (what the
//                                     performance target times), on a task_arena of n;
//                                     more pits of the same sizes carve more: 100 000
//                                     cover the tile about 10 times over
//   field+height/4096/10000/threads:2 normal and height maps (what -o and --height cost)
//   field+all/4096/10000/threads:2    every map: normal, height, ids, mask, moments
//   fixedcover/4096/<pits>/threads:2  as field, with the radii scaled by 1/sqrt(pits/10000)
//                                     so that the carved share stays about 60% (1 000 000
//                                     pits: radii 0.4 to 3.3 texels)
//   place/random/<pits>               drawing the pits (and measuring their coverage)
//   place/blue-noise/<pits>           the same plus 8 Lloyd iterations (CGAL)
//   place/coverage/0.6                pits added one by one until 60% is carved
#include <benchmark/benchmark.h>

#include <tbb/task_arena.h>

#include <cmath>
#include <vector>

#include "cgal/periodic_lloyd.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

namespace {

scratch::PitDistribution benchDistribution(double radiusScale = 1) {
  scratch::PitDistribution d;
  d.radius = {0.001 * radiusScale, 0.008 * radiusScale, true};
  d.depth = {0.2, 1, false};
  d.stretch = {1, 3, false};
  d.orientation = scratch::Orientation::Random;
  return d;
}

scratch::PitField benchField(uint64_t count, double radiusScale = 1) {
  scratch::GenerateOptions g;
  g.count = count;
  g.seed = 7;
  return scratch::PitField(scratch::generatePits(benchDistribution(radiusScale), g));
}

void field(benchmark::State& state, bool height, bool all, bool fixedCoverage) {
  const int side = int(state.range(0));
  const uint64_t pits = uint64_t(state.range(1));
  const int threads = int(state.range(2));
  const scratch::PitField f =
      benchField(pits, fixedCoverage ? 1 / std::sqrt(double(pits) / 10000.0) : 1.0);
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 4;
  o.wantHeight = height || all;
  o.wantIds = o.wantCoverage = o.wantMoments = all;
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    scratch::RasterMaps maps;
    arena.execute([&] { maps = scratch::rasterize(f, o); });
    benchmark::DoNotOptimize(maps.normal.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * int64_t(side) * side);
}

void place(benchmark::State& state, scratch::Placement placement) {
  scratch::GenerateOptions g;
  g.count = uint64_t(state.range(0));
  g.seed = 7;
  g.placement = placement;
  g.relax = [](std::vector<scratch::Vec2>& c) {
    std::vector<render::TorusPoint> p(c.size());
    for (size_t i = 0; i < c.size(); ++i) p[i] = {c[i].x, c[i].y};
    render::relaxPeriodicLloyd(p, 8);
    for (size_t i = 0; i < c.size(); ++i) c[i] = {p[i][0], p[i][1]};
  };
  for (auto _ : state) {
    auto pits = scratch::generatePits(benchDistribution(), g);
    benchmark::DoNotOptimize(pits.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void placeCoverage(benchmark::State& state) {
  scratch::GenerateOptions g;
  g.coverage = 0.6;
  g.seed = 7;
  g.coverageGrid = 4096;
  for (auto _ : state) {
    auto pits = scratch::generatePits(benchDistribution(), g);
    benchmark::DoNotOptimize(pits.data());
  }
}

}  // namespace

BENCHMARK_CAPTURE(field, normal, false, false, false)
    ->Name("field")
    ->ArgNames({"side", "pits", "threads"})
    ->Args({1024, 10000, 2})
    ->Args({2048, 10000, 2})
    ->Args({4096, 10000, 1})
    ->Args({4096, 10000, 2})
    ->Args({4096, 1000, 2})
    ->Args({4096, 100000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(field, height, true, false, false)
    ->Name("field+height")
    ->ArgNames({"side", "pits", "threads"})
    ->Args({4096, 10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(field, all, true, true, false)
    ->Name("field+all")
    ->ArgNames({"side", "pits", "threads"})
    ->Args({4096, 10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(field, fixedcover, false, false, true)
    ->Name("fixedcover")
    ->ArgNames({"side", "pits", "threads"})
    ->Args({4096, 1000, 2})
    ->Args({4096, 100000, 2})
    ->Args({4096, 1000000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(place, random, scratch::Placement::Random)
    ->Name("place/random")
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(place, blue, scratch::Placement::BlueNoise)
    ->Name("place/blue-noise")
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(placeCoverage)->Name("place/coverage/0.6")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
