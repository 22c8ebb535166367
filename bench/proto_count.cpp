// DIAGNOSTIC: a fixed amount of work for valgrind --tool=callgrind, whose instruction
// counts do not depend on what else runs on the machine (the timings of bench_mdf do,
// on a shared 2-core box). Each sweep<T, impl, variant> evaluates the 4096 inputs of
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
#include "proto_variants.h"

namespace {

using mdf::Variant;

template <class T>
using CurFn = T (*)(Variant, mdf::Lobe<T>, const mdf::Tilt<T>&, mdf::Vec3<T>);
template <class T>
using ProtoFn = T (*)(Variant, const proto::LobeTerms<T>&, const proto::Tilt<T>&, mdf::Vec3<T>);

enum class Impl { Libmdf, Proto };

template <class T, Impl I, Variant V>
[[gnu::noinline]] T sweep(const mdfbench::EvalInputs<T>& in,
                          const std::vector<proto::Tilt<T>>& ptilt) {
  T sum = 0;
  if constexpr (I == Impl::Libmdf) {
    CurFn<T> fn = &mdf::deformedMdf<T>;
    benchmark::DoNotOptimize(fn);
    for (size_t k = 0; k < in.h.size(); ++k)
      sum += fn(V, mdfbench::kBenchLobe<T>, in.tilt[k], in.h[k]);
  } else {
    ProtoFn<T> fn = &proto::deformed<proto::kAll, T>;
    benchmark::DoNotOptimize(fn);
    const auto terms = proto::LobeTerms<T>::from(mdfbench::kBenchLobe<T>);
    for (size_t k = 0; k < in.h.size(); ++k) sum += fn(V, terms, ptilt[k], in.h[k]);
  }
  return sum;
}

template <class T, Impl I>
void sweepAll(const mdfbench::EvalInputs<T>& in, const std::vector<proto::Tilt<T>>& pt) {
  T s = sweep<T, I, Variant::Nmap>(in, pt) + sweep<T, I, Variant::Aniso>(in, pt) +
        sweep<T, I, Variant::Mdf>(in, pt) + sweep<T, I, Variant::MdfJacobian>(in, pt) +
        sweep<T, I, Variant::Mobius>(in, pt);
  if constexpr (I == Impl::Libmdf) s += sweep<T, I, Variant::Frame>(in, pt);
  benchmark::DoNotOptimize(s);
}

template <class T>
void run() {
  const auto in = mdfbench::makeEvalInputs<T>();
  std::vector<proto::Tilt<T>> pt;
  for (const auto& t : in.tilt) pt.push_back(proto::Tilt<T>::from(t));
  sweepAll<T, Impl::Libmdf>(in, pt);
  sweepAll<T, Impl::Proto>(in, pt);
}

}  // namespace

int main() {
  run<float>();
  run<double>();
  std::printf("%zu evaluations per sweep\n", mdfbench::kInputCount);
  return 0;
}
