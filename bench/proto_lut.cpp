// PROTOTYPE: lookupLut (libmdf/src/lut.cpp) with the change L1 proposed in
// docs/benchmarks.md, timed against the real one in the same run, and its results compared
// with the real one's. (The tabulate() prototypes P1-P3 that this file held are in
// libmdf's tabulate() now.)
//
//   protolookup/<impl>/<M>x<N>   lookupLut at random (q, Δ), ns per lookup
//     libmdf  mdf::lookupLut as it is
//     L1      inverseConcentric with sqrt(x² + y²) in place of std::hypot (the points
//             are in the unit disk: no overflow to guard against), and the texel
//             coordinates and weights inside a tile computed once instead of once per
//             each of the four tiles
//   proto_lut --check   the largest difference of L1 against lookupLut
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "bench_inputs.h"
#include "mdf/lut.h"

namespace {

using mdf::LutContent;
using mdf::Variant;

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
    const float d =
        proto ? lookupL1(lut, pts[k].q, pts[k].delta) : mdf::lookupLut(lut, pts[k].q, pts[k].delta);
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::strcmp(argv[k], "--check") == 0) return check();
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
