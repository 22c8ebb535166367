// ns per evaluation of deformedMdf (libmdf/include/mdf/variants.h) for every variant,
// in float and in double, over a fixed pre-generated set of realistic inputs
// (bench_inputs.h). Targets: mdf <= 1.3x nmap, mdf-jacobian and mobius
// <= 1.5x nmap.
//
// One benchmark iteration is one evaluation, so the reported time is ns per evaluation.
// The inputs are cycled through with a mask, consecutive evaluations are independent
// (this measures throughput, as a bake or a render loop sees it), and every result goes
// through benchmark::DoNotOptimize so nothing is folded or dropped.
//
// Families:
//   eval/<T>/<variant>         the reference measure: one call of the out-of-line
//                              mdf::deformedMdf<T> through an opaque function pointer,
//                              the variant and the lobe run-time arguments. Nothing can
//                              be inlined into the loop or hoisted out of it, so the
//                              number does not move with GCC's inlining choices for
//                              this file (it did, by up to 2.5x, when the loop called
//                              deformedMdf directly: docs/benchmarks.md)
//   eval_disk/<T>/<variant>    the same for the disk-point overload
//                              deformedMdf(v, lobe, tilt, q) that tabulate() calls
//                              (adds diskToHemisphere(q): a hypot and a sqrt)
//   eval_inline/<T>/<variant>  deformedMdf called directly with the variant a
//                              compile-time constant and the lobe opaque at each call:
//                              what an inlining caller may get (unstable, see above)
//   eval_hoisted/<T>/<variant> the same with the lobe a loop constant, so that the
//                              compiler may hoist lobe-only work (logNormalization)
//   eval/<T>/loop              the harness alone: loads and sink, no evaluation
//   batch/<T>/<variant>        deformedMdfBatch (batch.h) over all the inputs at once,
//                              each point with its own tilt: one iteration is the batch
//                              of kInputCount = 4096 points (divide the time by 4096 for
//                              ns per evaluation); the vector kernel (AVX2), or the
//                              scalar loop where the CPU has none
//   batch_shared/<T>/<variant> the same with one tilt for all the points, as a LUT
//                              bake calls it (one tilt per row of a tile)
//   brdf/<T>/<variant>         the whole specularBrdf<T> (brdf.h) through a function
//                              pointer, for random l and v: the cost of shading, which
//                              the "per pixel" ratios of MATH.md section 4 compare;
//                              l or v below ñ's horizon return 0 early, as in use
//
// scripts/bench.sh runs this and prints the ratios against nmap.
#include <benchmark/benchmark.h>

#include <span>
#include <string>
#include <vector>

#include "bench_inputs.h"
#include "mdf/batch.h"
#include "mdf/brdf.h"
#include "mdf/variants.h"

namespace {

using mdf::Variant;
using mdfbench::kInputCount;

template <class T>
const mdfbench::EvalInputs<T>& inputs() {
  static const mdfbench::EvalInputs<T> in = mdfbench::makeEvalInputs<T>();
  return in;
}

template <class T>
const char* typeName() {
  return sizeof(T) == sizeof(float) ? "float" : "double";
}

template <class T>
using EvalFn = T (*)(Variant, const mdf::Lobe<T>&, const mdf::Tilt<T>&, mdf::Vec3<T>);
template <class T>
using EvalDiskFn = T (*)(Variant, const mdf::Lobe<T>&, const mdf::Tilt<T>&, mdf::Vec2<T>);
template <class T>
using BrdfFn = mdf::Vec3<T> (*)(const mdf::Material<T>&, const mdf::Tilt<T>&, mdf::Vec3<T>,
                                mdf::Vec3<T>);

template <class T>
void evalCall(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  EvalFn<T> fn = &mdf::deformedMdf<T>;
  benchmark::DoNotOptimize(fn);  // opaque: an indirect call, never inlined
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  size_t k = 0;
  for (auto _ : state) {
    const T d = fn(v, lobe, in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T>
void evalDisk(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  EvalDiskFn<T> fn = &mdf::deformedMdf<T>;
  benchmark::DoNotOptimize(fn);
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  size_t k = 0;
  for (auto _ : state) {
    const T d = fn(v, lobe, in.tilt[k], in.q[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

// The lobe as an opaque value at every call: the compiler may not hoist the work that
// depends on the lobe alone (logNormalization) out of the loop.
template <class T>
mdf::Lobe<T> opaqueLobe() {
  mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  benchmark::DoNotOptimize(lobe);
  return lobe;
}

template <class T, Variant V>
void evalInline(benchmark::State& state) {
  const auto& in = inputs<T>();
  size_t k = 0;
  for (auto _ : state) {
    const T d = mdf::deformedMdf(V, opaqueLobe<T>(), in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T, Variant V>
void evalHoisted(benchmark::State& state) {
  const auto& in = inputs<T>();
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  size_t k = 0;
  for (auto _ : state) {
    const T d = mdf::deformedMdf(V, lobe, in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T>
void brdf(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  BrdfFn<T> fn = &mdf::specularBrdf<T>;
  benchmark::DoNotOptimize(fn);
  mdf::Material<T> m;
  m.variant = v;
  m.lobe = mdfbench::kBenchLobe<T>;
  m.f0 = mdf::Vec3<T>(T(0.913), T(0.922), T(0.924));  // aluminium
  size_t k = 0;
  for (auto _ : state) {
    const mdf::Vec3<T> f = fn(m, in.tilt[k], in.l[k], in.v[k]);
    benchmark::DoNotOptimize(f);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

// The harness alone: the loads and the sink of one evaluation, no mathematics.
template <class T>
void evalLoop(benchmark::State& state) {
  const auto& in = inputs<T>();
  size_t k = 0;
  for (auto _ : state) {
    const T d = in.h[k].z + in.tilt[k].c;
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T>
void batchCall(benchmark::State& state, Variant v, bool sharedTilt) {
  const auto& in = inputs<T>();
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  std::vector<T> out(kInputCount);
  const std::span<const mdf::Tilt<T>> tilts = sharedTilt
                                                  ? std::span<const mdf::Tilt<T>>(in.tilt.data(), 1)
                                                  : std::span<const mdf::Tilt<T>>(in.tilt);
  for (auto _ : state) {
    mdf::deformedMdfBatch(v, lobe, tilts, in.h, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  // No per-evaluation counter: the CSV reporter wants the same counters in every run.
  // The time is per batch of kInputCount; items_per_second counts evaluations.
  state.SetItemsProcessed(state.iterations() * int64_t(kInputCount));
}

std::string benchName(const char* family, const char* type, Variant v) {
  std::string name = family;
  name += '/';
  name += type;
  name += '/';
  name += mdf::variantName(v);
  return name;
}

template <class T, Variant V>
void registerInline() {
  benchmark::RegisterBenchmark(benchName("eval_inline", typeName<T>(), V).c_str(),
                               evalInline<T, V>);
  benchmark::RegisterBenchmark(benchName("eval_hoisted", typeName<T>(), V).c_str(),
                               evalHoisted<T, V>);
}

template <class T>
void registerType() {
  const char* tn = typeName<T>();
  for (Variant v : mdf::kAllVariants)
    benchmark::RegisterBenchmark(benchName("eval", tn, v).c_str(), evalCall<T>, v);
  benchmark::RegisterBenchmark((std::string("eval/") + tn + "/loop").c_str(), evalLoop<T>);
  for (Variant v : mdf::kAllVariants)
    benchmark::RegisterBenchmark(benchName("batch", tn, v).c_str(), batchCall<T>, v, false);
  for (Variant v : mdf::kAllVariants)
    benchmark::RegisterBenchmark(benchName("batch_shared", tn, v).c_str(), batchCall<T>, v, true);
  for (Variant v : mdf::kAllVariants)
    benchmark::RegisterBenchmark(benchName("eval_disk", tn, v).c_str(), evalDisk<T>, v);
  for (Variant v : mdf::kAllVariants)
    benchmark::RegisterBenchmark(benchName("brdf", tn, v).c_str(), brdf<T>, v);
  registerInline<T, Variant::Aniso>();
  registerInline<T, Variant::Nmap>();
  registerInline<T, Variant::Frame>();
  registerInline<T, Variant::Mdf>();
  registerInline<T, Variant::MdfJacobian>();
  registerInline<T, Variant::Mobius>();
}

}  // namespace

int main(int argc, char** argv) {
  registerType<float>();
  registerType<double>();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
