// The maps fitted for a stock engine (libscratch/fit.h, MATH.md section 17) against the
// target of issue "what a stock engine shows": a 2048² map with all its mips fitted in at
// most 3 s on the 2 cores. Results: docs/benchmarks.md, section "fit".
//
// The map: fig4-pits-like round pits (400, radius 0.01 to 0.03, depth 0.3 to 1) at 2048²,
// 2×2 sub-samples, with their slope moments; its box mip chain (with moments) made once
// before the timings. Families (wall-clock time, UseRealTime; items = base texels; cpu_s
// = CPU seconds of every thread per iteration, from getrusage):
//   fit-mips/2048     the file's choice at level 0 (both models' errors), then every level
//                     fitted for it: what the export of a mipped fit takes
//   chain/2048        the mip chain with its moments alone (scratch::surfaceMips)
//   level0/2048       one fit of level 0 (one model)
//   consistent/2048   what the export's fit = "engine" takes (MATH.md 17.6): the box mips
//                     of the normals above level 0, the file's choice at level 0, every
//                     level's L2 fit of its mixture, the pull-push of the four channels
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <vector>

#include "scratch/fit.h"
#include "scratch/fit_mips.h"
#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"

namespace {

constexpr int kSide = 2048;
const scratch::AsLobe kBase{200, 10, 0};

const scratch::SurfaceMap& baseMap() {
  static const scratch::SurfaceMap m = [] {
    scratch::PitDistribution d;
    d.radius = {0.01, 0.03, false};
    d.depth = {0.3, 1, false};
    scratch::GenerateOptions g;
    g.count = 400;
    const scratch::PitField field(scratch::generatePits(d, g));
    scratch::RasterOptions o;
    o.width = o.height = kSide;
    o.samples = 2;
    o.wantHeight = false;
    o.wantMoments = true;
    return scratch::surfaceFromRaster(scratch::rasterize(field, o));
  }();
  return m;
}

const std::vector<scratch::SurfaceMap>& chain() {
  static const std::vector<scratch::SurfaceMap> c = scratch::surfaceMips(baseMap());
  return c;
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void finish(benchmark::State& state, double cpu) {
  state.counters["cpu_s"] = benchmark::Counter(cpu, benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

void fitMips(benchmark::State& state) {
  const auto& levels = chain();
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = cpuSeconds();
    const scratch::FittedMaps first = scratch::fitForStockEngine(levels[0], kBase);
    std::vector<scratch::FittedMaps> rest;
    for (size_t l = 1; l < levels.size(); ++l)
      rest.push_back(scratch::fitStockMaps(levels[l], kBase, first.model));
    benchmark::DoNotOptimize(rest.data());
    cpu += cpuSeconds() - c0;
  }
  finish(state, cpu);
}

void mipChain(benchmark::State& state) {
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = cpuSeconds();
    auto levels = scratch::surfaceMips(baseMap());
    benchmark::DoNotOptimize(levels.data());
    cpu += cpuSeconds() - c0;
  }
  finish(state, cpu);
}

void level0(benchmark::State& state) {
  const auto& levels = chain();
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = cpuSeconds();
    auto f = scratch::fitStockMaps(levels[0], kBase, scratch::StockModel::Extension);
    benchmark::DoNotOptimize(f.gltf.data());
    cpu += cpuSeconds() - c0;
  }
  finish(state, cpu);
}

void consistent(benchmark::State& state) {
  // Level 0 as the export hands it over (moved into the chain, not copied).
  std::vector<scratch::SurfaceMap> levels = {baseMap()};
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = cpuSeconds();
    // As bake::boxMipChain: above level 0 the normals alone.
    levels.resize(1);
    const scratch::SurfaceMap& m = levels[0];
    levels.push_back(scratch::downsample({m.width, m.height, m.normal, {}}));
    while (levels.back().width > 1) levels.push_back(scratch::downsample(levels.back()));
    const scratch::FittedMaps f = scratch::fitMipConsistent(levels, kBase);
    benchmark::DoNotOptimize(f.gltf.data());
    cpu += cpuSeconds() - c0;
  }
  finish(state, cpu);
}

}  // namespace

BENCHMARK(consistent)->Name("consistent/2048")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(fitMips)->Name("fit-mips/2048")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(mipChain)->Name("chain/2048")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(level0)->Name("level0/2048")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
