// DIAGNOSTIC: a fixed amount of work for valgrind --tool=callgrind, whose instruction
// counts do not depend on what else runs on the machine (the timings of bench_mdf do,
// on a shared 2-core box). Each sweep<T, variant> evaluates the 4096 inputs of
// bench_inputs.h once, through an opaque function pointer, like bench_mdf's eval/:
//
//   valgrind --tool=callgrind --callgrind-out-file=cg.out build/.../bench/proto_count
//   callgrind_annotate --inclusive=yes cg.out | grep sweep
//
// Inclusive Ir of a sweep / 4096 = instructions per evaluation; the callees show which
// libm functions each evaluation calls and how often (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <cstdio>

#include "bench_inputs.h"
#include "mdf/variants.h"

namespace {

using mdf::Variant;

template <class T>
using EvalFn = T (*)(Variant, const mdf::Lobe<T>&, const mdf::Tilt<T>&, mdf::Vec3<T>);

template <class T, Variant V>
[[gnu::noinline]] T sweep(const mdfbench::EvalInputs<T>& in) {
  T sum = 0;
  EvalFn<T> fn = &mdf::deformedMdf<T>;
  benchmark::DoNotOptimize(fn);
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  for (size_t k = 0; k < in.h.size(); ++k) sum += fn(V, lobe, in.tilt[k], in.h[k]);
  return sum;
}

template <class T>
void run() {
  const auto in = mdfbench::makeEvalInputs<T>();
  T s = sweep<T, Variant::Nmap>(in) + sweep<T, Variant::Aniso>(in) + sweep<T, Variant::Mdf>(in) +
        sweep<T, Variant::MdfJacobian>(in) + sweep<T, Variant::Mobius>(in) +
        sweep<T, Variant::Frame>(in);
  benchmark::DoNotOptimize(s);
}

}  // namespace

int main() {
  run<float>();
  run<double>();
  std::printf("%zu evaluations per sweep\n", mdfbench::kInputCount);
  return 0;
}
