// PROTOTYPE: a copy of libmdf's tabulate() (libmdf/src/lut.cpp) with the changes
// proposed in docs/benchmarks.md, timed against the real one in the same run, and its
// table compared with the real one's.
//
//   protobake/<step>/<variant>/threads:<n>   64⁴ entries (M = N = 64), wall-clock
//     libmdf  mdf::tabulate as it is
//     P1      the N² unit vectors h (not only the disk points) computed once per bake,
//             and the Vec3 overload of deformedMdf called (no diskToHemisphere, i.e. no
//             hypot + sqrt, per entry)
//     P2      P1 + the variants of proto_variants.h (R1-R3, R5-R7, R9), lobe terms once
//     P3      P2 + the pixel buffer neither zero-filled nor touched by the calling
//             thread: 2 MiB aligned, madvise(MADV_HUGEPAGE), first touched by the
//             workers that write it
//   protolookup/<impl>/<M>x<N>   lookupLut at random (q, Δ), ns per lookup
//     libmdf  mdf::lookupLut as it is
//     L1      inverseConcentric with sqrt(x² + y²) in place of std::hypot (the points
//             are in the unit disk: no overflow to guard against), and the texel
//             coordinates and weights inside a tile computed once instead of once per
//             each of the four tiles
//   proto_lut --check   max |proto - libmdf| / libmdf over the table (P2 = P3 values),
//                       and the largest difference of L1 against lookupLut
#include <benchmark/benchmark.h>

#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "bench_inputs.h"
#include "mdf/lut.h"
#include "proto_variants.h"

namespace {

using mdf::LutContent;
using mdf::Variant;

constexpr mdf::LutLayout kLayout{64, 64};

enum class Step { P1, P2, P3 };

// A float buffer that is not value-initialised; with `huge`, 2 MiB aligned and marked
// for transparent huge pages (Linux; THP is in "madvise" mode on this machine).
struct Buffer {
  float* data = nullptr;
  size_t size = 0;
  Buffer(size_t n, bool huge) : size(n) {
    const size_t bytes = n * sizeof(float);
    if (huge) {
      const size_t align = size_t(2) << 20;
      data = static_cast<float*>(std::aligned_alloc(align, (bytes + align - 1) / align * align));
      madvise(data, bytes, MADV_HUGEPAGE);
    } else {
      data = static_cast<float*>(std::malloc(bytes));
    }
  }
  ~Buffer() { std::free(data); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
};

// The body of tabulate() for content Mdf, with the steps above. Writes into `out`
// (side² floats).
void protoTabulate(Step step, Variant v, mdf::Lobe<double> lobe, float* out) {
  const int M = kLayout.deltaRes, N = kLayout.hRes;
  const int64_t side = kLayout.side();
  std::vector<mdf::Vec3<double>> h(size_t(N) * N);
  for (int b = 0; b < N; ++b)
    for (int a = 0; a < N; ++a)
      h[size_t(b) * N + a] = mdf::diskToHemisphere(mdf::lutPoint(kLayout, a, b));
  const proto::LobeTerms<double> terms = proto::LobeTerms<double>::from(lobe);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, int64_t(M) * M), [&](const auto& r) {
    for (int64_t tile = r.begin(); tile != r.end(); ++tile) {
      const int i = int(tile % M), j = int(tile / M);
      const mdf::Tilt<double> tilt = mdf::Tilt<double>::fromDelta(mdf::lutDelta(kLayout, i, j));
      const proto::Tilt<double> ptilt = proto::Tilt<double>::from(tilt);
      for (int b = 0; b < N; ++b) {
        float* row = out + ((int64_t(j) * N + b) * side + int64_t(i) * N);
        const mdf::Vec3<double>* hr = h.data() + size_t(b) * N;
        if (step == Step::P1) {
          for (int a = 0; a < N; ++a) row[a] = float(mdf::deformedMdf(v, lobe, tilt, hr[a]));
        } else {
          for (int a = 0; a < N; ++a) row[a] = float(proto::deformed(v, terms, ptilt, hr[a]));
        }
      }
    }
  });
}

void bakeLibmdf(benchmark::State& state, Variant v, int threads) {
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    mdf::LutImage lut;
    arena.execute([&] {
      lut = mdf::tabulate(LutContent::Mdf, v, mdfbench::kBenchLobe<double>, kLayout);
    });
    benchmark::DoNotOptimize(lut.pixels.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kLayout.texels());
}

void bakeProto(benchmark::State& state, Step step, Variant v, int threads) {
  tbb::task_arena arena(threads);
  for (auto _ : state) {
    if (step == Step::P3) {
      Buffer buf(size_t(kLayout.texels()), true);
      arena.execute([&] { protoTabulate(step, v, mdfbench::kBenchLobe<double>, buf.data); });
      benchmark::DoNotOptimize(buf.data);
    } else {
      std::vector<float> pixels(size_t(kLayout.texels()));  // zero-filled, as tabulate
      arena.execute([&] { protoTabulate(step, v, mdfbench::kBenchLobe<double>, pixels.data()); });
      benchmark::DoNotOptimize(pixels.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kLayout.texels());
}

// ---- lookup ----------------------------------------------------------------------

mdf::Vec2<double> inverseConcentricSqrt(mdf::Vec2<double> p) {
  const double r = std::sqrt(p.x * p.x + p.y * p.y);
  if (r == 0) return {0, 0};
  constexpr double k4OverPi = 4 / mdf::kPi<double>;
  if (std::abs(p.x) >= std::abs(p.y)) {
    const double a = std::copysign(r, p.x);
    return {a, a * k4OverPi * std::atan(p.y / p.x)};
  }
  const double b = std::copysign(r, p.y);
  return {b * k4OverPi * std::atan(p.x / p.y), b};
}

// lookupLut (libmdf/src/lut.cpp) with L1. Same interpolation, same clamps.
float lookupL1(const mdf::LutImage& lut, mdf::Vec2<double> q, mdf::Vec2<double> delta) {
  const int M = lut.layout.deltaRes, N = lut.layout.hRes;
  const int64_t side = lut.layout.side();
  const mdf::Vec2<double> sq = inverseConcentricSqrt(q);
  const double x = std::clamp((sq.x + 1) * 0.5 * N - 0.5, 0.0, double(N - 1));
  const double y = std::clamp((1 - sq.y) * 0.5 * N - 0.5, 0.0, double(N - 1));
  const int x0 = std::min(int(x), N - 1), y0 = std::min(int(y), N - 1);
  const int x1 = std::min(x0 + 1, N - 1), y1 = std::min(y0 + 1, N - 1);
  const double tx = x - x0, ty = y - y0;
  const mdf::Vec2<double> sd = inverseConcentricSqrt(delta);
  const double dx = std::clamp((sd.x + 1) * 0.5 * M - 0.5, 0.0, double(M - 1));
  const double dy = std::clamp((1 - sd.y) * 0.5 * M - 0.5, 0.0, double(M - 1));
  const int i0 = std::min(int(dx), M - 1), j0 = std::min(int(dy), M - 1);
  const int i1 = std::min(i0 + 1, M - 1), j1 = std::min(j0 + 1, M - 1);
  const double wx = dx - i0, wy = dy - j0;
  const float* px = lut.pixels.data();
  auto tile = [&](int i, int j) {
    const float* o = px + (int64_t(j) * N * side + int64_t(i) * N);
    const double v00 = o[y0 * side + x0], v10 = o[y0 * side + x1];
    const double v01 = o[y1 * side + x0], v11 = o[y1 * side + x1];
    return double(float((v00 * (1 - tx) + v10 * tx) * (1 - ty) + (v01 * (1 - tx) + v11 * tx) * ty));
  };
  const double a = tile(i0, j0), b = tile(i1, j0), c = tile(i0, j1), d = tile(i1, j1);
  return float((a * (1 - wx) + b * wx) * (1 - wy) + (c * (1 - wx) + d * wx) * wy);
}

struct LookupPoint {
  mdf::Vec2<double> q, delta;
};

std::vector<LookupPoint> lookupPoints() {
  std::mt19937_64 rng(7);  // the points of bench_lut's lookup/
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

const mdf::LutImage& lookupTable(mdf::LutLayout layout) {
  static const mdf::LutImage big =
      mdf::tabulate(LutContent::Mdf, Variant::Mdf, mdfbench::kBenchLobe<double>, {64, 64});
  static const mdf::LutImage small =
      mdf::tabulate(LutContent::Mdf, Variant::Mdf, mdfbench::kBenchLobe<double>, {16, 32});
  return layout.deltaRes == 64 ? big : small;
}

void lookup(benchmark::State& state, bool proto, mdf::LutLayout layout) {
  const mdf::LutImage& lut = lookupTable(layout);
  const std::vector<LookupPoint> pts = lookupPoints();
  size_t k = 0;
  for (auto _ : state) {
    const float d = proto ? lookupL1(lut, pts[k].q, pts[k].delta)
                          : mdf::lookupLut(lut, pts[k].q, pts[k].delta);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (mdfbench::kInputCount - 1);
  }
}

int check() {
  for (mdf::LutLayout layout : {mdf::LutLayout{64, 64}, mdf::LutLayout{16, 32}}) {
    const mdf::LutImage& lut = lookupTable(layout);
    double maxRel = 0;
    for (const LookupPoint& p : lookupPoints()) {
      const double a = mdf::lookupLut(lut, p.q, p.delta), b = lookupL1(lut, p.q, p.delta);
      if (a > 1e-30) maxRel = std::max(maxRel, std::abs(a - b) / a);
    }
    std::printf("lookup L1 %dx%d: max rel difference to lookupLut %.3g\n", layout.deltaRes,
                layout.hRes, maxRel);
  }
  for (Variant v : {Variant::Nmap, Variant::Mdf, Variant::MdfJacobian, Variant::Mobius}) {
    const mdf::LutImage ref =
        mdf::tabulate(LutContent::Mdf, v, mdfbench::kBenchLobe<double>, kLayout);
    for (Step step : {Step::P1, Step::P2}) {
      std::vector<float> mine(size_t(kLayout.texels()));
      protoTabulate(step, v, mdfbench::kBenchLobe<double>, mine.data());
      double maxRel = 0;
      size_t differ = 0;
      for (size_t k = 0; k < mine.size(); ++k) {
        const double a = ref.pixels[k], b = mine[k];
        if (a != b) ++differ;
        if (a > 1e-30) maxRel = std::max(maxRel, std::abs(a - b) / a);
        else if (b > 1e-30) maxRel = std::max(maxRel, 1.0);
      }
      std::printf("%-13s %s: %zu of %zu entries differ from libmdf's table, max rel %.3g\n",
                  std::string(mdf::variantName(v)).c_str(), step == Step::P1 ? "P1" : "P2",
                  differ, mine.size(), maxRel);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::strcmp(argv[k], "--check") == 0) return check();
  for (Variant v : {Variant::Nmap, Variant::Mdf, Variant::MdfJacobian, Variant::Mobius}) {
    for (int threads : {1, 2}) {
      // Built with += only: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
      std::string tail = "/";
      tail += mdf::variantName(v);
      tail += "/threads:";
      tail += std::to_string(threads);
      auto reg = [&](const char* step, auto fn, auto... args) {
        std::string name = "protobake/";
        name += step;
        name += tail;
        benchmark::RegisterBenchmark(name.c_str(), fn, args...)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->MeasureProcessCPUTime();
      };
      reg("libmdf", bakeLibmdf, v, threads);
      reg("P1", bakeProto, Step::P1, v, threads);
      reg("P2", bakeProto, Step::P2, v, threads);
      reg("P3", bakeProto, Step::P3, v, threads);
    }
  }
  for (mdf::LutLayout layout : {mdf::LutLayout{64, 64}, mdf::LutLayout{16, 32}}) {
    for (bool proto : {false, true}) {
      std::string name = "protolookup/";
      name += proto ? "L1/" : "libmdf/";
      name += std::to_string(layout.deltaRes) + "x" + std::to_string(layout.hRes);
      benchmark::RegisterBenchmark(name.c_str(), lookup, proto, layout);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
