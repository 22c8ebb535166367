// LUT bake throughput and lookup cost (libmdf/include/mdf/lut.h). Target: 64⁴ entries
// (M = N = 64) in at most 0.5 s on the 2 cores, the written file excluded.
//
// Families:
//   bake/<content>/<variant>/threads:<n>  tabulate() of M = N = 64 on a tbb::task_arena
//                                         of n threads; wall-clock time (UseRealTime),
//                                         items = table entries
//   bake/alloc                            only the 64 MiB zero-filled pixel vector as
//                                         tabulate() allocates it: its share of a bake
//   bake/alloc_plain                      the same by a plain resize(), as it was
//   lookup/<M>x<N>                        lookupLut() at random (q, Δ), ns per lookup;
//                                         64x64 is the 64 MiB table (DRAM-bound), 16x32
//                                         a 1 MiB one (cache-resident)
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include <tbb/task_arena.h>

#include "bench_inputs.h"
#include "mdf/lut.h"

namespace {

using mdf::LutContent;
using mdf::Variant;

constexpr mdf::LutLayout kBakeLayout{64, 64};

void bake(benchmark::State& state, LutContent content, Variant v, int threads) {
  tbb::task_arena arena(threads);
  const mdf::Lobe<double> lobe = mdfbench::kBenchLobe<double>;
  for (auto _ : state) {
    mdf::LutImage lut;
    arena.execute([&] { lut = mdf::tabulate(content, v, lobe, kBakeLayout); });
    benchmark::DoNotOptimize(lut.pixels.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBakeLayout.texels());
}

// The table's allocation as tabulate() does it (mdf::detail::resizeZeroed): the
// capacity reserved and marked for transparent huge pages before the zero-fill, so that
// the 16 384 first-touch page faults of 4 KiB become 32 of 2 MiB. bake/alloc_plain is the
// plain resize() it replaced.
void bakeAlloc(benchmark::State& state, bool huge) {
  const size_t n = size_t(kBakeLayout.texels());
  for (auto _ : state) {
    std::vector<float> pixels;
    if (huge)
      mdf::detail::resizeZeroed(pixels, n);
    else
      pixels.resize(n);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBakeLayout.texels());
}

struct LookupPoint {
  mdf::Vec2<double> q, delta;
};

std::vector<LookupPoint> lookupPoints() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  auto disk = [&](double radius) {
    for (;;) {
      const mdf::Vec2<double> p(uni(rng), uni(rng));
      if (p.x * p.x + p.y * p.y < 1) return p * radius;
    }
  };
  std::vector<LookupPoint> pts(mdfbench::kInputCount);
  for (auto& p : pts) p = {disk(1.0), disk(mdfbench::kMaxTilt)};
  return pts;
}

void lookup(benchmark::State& state, mdf::LutLayout layout) {
  const mdf::LutImage lut =
      mdf::tabulate(LutContent::Mdf, Variant::Mdf, mdfbench::kBenchLobe<double>, layout);
  const std::vector<LookupPoint> pts = lookupPoints();
  size_t k = 0;
  for (auto _ : state) {
    const float d = mdf::lookupLut(lut, pts[k].q, pts[k].delta);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (mdfbench::kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

int main(int argc, char** argv) {
  struct BakeCase {
    LutContent content;
    Variant variant;
  };
  const BakeCase cases[] = {{LutContent::Mdf, Variant::Nmap},
                            {LutContent::Mdf, Variant::Mdf},
                            {LutContent::Mdf, Variant::MdfJacobian},
                            {LutContent::Mdf, Variant::Mobius},
                            {LutContent::Warp, Variant::Mdf}};
  for (const BakeCase& c : cases) {
    for (int threads : {1, 2}) {
      // Built with += only: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
      std::string name = "bake/";
      name += mdf::lutContentName(c.content);
      if (c.content == LutContent::Mdf) {
        name += '/';
        name += mdf::variantName(c.variant);
      }
      name += "/threads:";
      name += std::to_string(threads);
      benchmark::RegisterBenchmark(name.c_str(), bake, c.content, c.variant, threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->MeasureProcessCPUTime();
    }
  }
  benchmark::RegisterBenchmark("bake/alloc", bakeAlloc, true)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("bake/alloc_plain", bakeAlloc, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("lookup/64x64", lookup, mdf::LutLayout{64, 64});
  benchmark::RegisterBenchmark("lookup/16x32", lookup, mdf::LutLayout{16, 32});
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
