// PROTOTYPE / DIAGNOSTIC, not a libmdf benchmark: ns per call of the libm functions
// that deformedMdf is built from, in float and double, on this machine's glibc. It
// explains the eval/ numbers of bench_mdf (docs/benchmarks.md, "Why").
//
//   math/<T>/<fn>   throughput, independent calls over 4096 pre-generated arguments
//
// "log1p_kahan" is log1p(x) computed as log(w)·x/(w - 1) with w = 1 + x (x when w == 1):
// Goldberg 1991, Theorem 4 / Kahan; accurate to a few ulps given an accurate log.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr size_t kCount = 4096;

template <class T>
struct Args {
  std::vector<T> x, y, u;  // x, y in [-0.7, 0.7]; u in (0, 1) (u = x² + y² of a disk point)
  std::vector<T> neg;      // in [-60, 0]: exp's argument for ex = 200 lobes
};

template <class T>
const Args<T>& args() {
  static const Args<T> a = [] {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    Args<T> r;
    for (size_t k = 0; k < kCount; ++k) {
      r.x.push_back(T(1.4 * uni(rng) - 0.7));
      r.y.push_back(T(1.4 * uni(rng) - 0.7));
      r.u.push_back(T(0.999 * uni(rng) + 1e-4));
      r.neg.push_back(T(-60 * uni(rng)));
    }
    return r;
  }();
  return a;
}

template <class T>
T log1pKahan(T x) {
  const T w = T(1) + x;
  if (w == T(1)) return x;
  return std::log(w) * (x / (w - T(1)));
}

template <class T, class F>
void run(benchmark::State& state, F f) {
  const Args<T>& a = args<T>();
  size_t k = 0;
  for (auto _ : state) {
    const T r = f(a, k);
    benchmark::DoNotOptimize(r);
    k = (k + 1) & (kCount - 1);
  }
}

template <class T>
void registerType(const char* tn) {
  auto reg = [&](const char* fn, auto f) {
    benchmark::RegisterBenchmark((std::string("math/") + tn + "/" + fn).c_str(),
                                 [f](benchmark::State& s) { run<T>(s, f); });
  };
  reg("load_only", [](const Args<T>& a, size_t k) { return a.u[k] + a.x[k]; });
  reg("div", [](const Args<T>& a, size_t k) { return a.x[k] / a.u[k]; });
  reg("sqrt", [](const Args<T>& a, size_t k) { return std::sqrt(a.u[k]); });
  reg("hypot", [](const Args<T>& a, size_t k) { return std::hypot(a.x[k], a.y[k]); });
  reg("sqrt_x2y2", [](const Args<T>& a, size_t k) {
    return std::sqrt(a.x[k] * a.x[k] + a.y[k] * a.y[k]);
  });
  reg("log", [](const Args<T>& a, size_t k) { return std::log(a.u[k]); });
  reg("log1p", [](const Args<T>& a, size_t k) { return std::log1p(-a.u[k]); });
  reg("log1p_kahan", [](const Args<T>& a, size_t k) { return log1pKahan(-a.u[k]); });
  reg("exp", [](const Args<T>& a, size_t k) { return std::exp(a.neg[k]); });
  reg("atan", [](const Args<T>& a, size_t k) { return std::atan(a.x[k]); });
}

}  // namespace

int main(int argc, char** argv) {
  registerType<float>("float");
  registerType<double>("double");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
