// ns per evaluation of deformedMdf (libmdf/include/mdf/variants.h) for every variant,
// in float and in double, over a fixed pre-generated set of realistic inputs
// (bench_inputs.h). Issue 2, "Performance": mdf <= 1.3x nmap, mdf-jacobian and
// mobius <= 1.5x nmap.
//
// One benchmark iteration is one evaluation, so the reported time is ns per evaluation.
// The inputs are cycled through with a mask, consecutive evaluations are independent
// (this measures throughput, as a bake or a render loop sees it), and every result goes
// through benchmark::DoNotOptimize so nothing is folded or dropped.
//
// Families:
//   eval/<T>/<variant>           the variant fixed at compile time (the switch folds),
//                                the lobe opaque at each call: the cost of one call
//   eval_hoisted/<T>/<variant>   the same with the lobe a loop constant, so that the
//                                compiler may hoist lobe-only work (logNormalization)
//   eval_dispatch/<T>/<variant>  the variant read at run time, as tabulate() and the CLI
//                                call it (one well-predicted indirect branch more);
//                                lobe opaque
//   eval_disk/<T>/<variant>      the disk-point overload deformedMdf(v, lobe, tilt, q),
//                                which tabulate() calls (adds diskToHemisphere(q))
//   eval/<T>/loop                the same loop with no evaluation: the harness overhead
//   brdf/<T>/<variant>           the whole specular BRDF specularBrdf() (brdf.h) for
//                                random l and v: the cost of shading, which the
//                                "per pixel" ratios of MATH.md section 4 compare; l or v
//                                below ñ's horizon return 0 early, as they do in use
//
// scripts/bench.sh runs this and prints the ratios against nmap.
#include <benchmark/benchmark.h>

#include <string>

#include "bench_inputs.h"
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

// The lobe as an opaque value at every call: the compiler may not hoist the work that
// depends on the lobe alone (logNormalization) out of the loop. This is the cost of one
// call of the API, what a renderer with a lobe per pixel or per material pays.
template <class T>
mdf::Lobe<T> opaqueLobe() {
  mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  benchmark::DoNotOptimize(lobe);
  return lobe;
}

template <class T, Variant V>
void evalFixed(benchmark::State& state) {
  const auto& in = inputs<T>();
  size_t k = 0;
  for (auto _ : state) {
    const T d = mdf::deformedMdf(V, opaqueLobe<T>(), in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

// The lobe a loop constant: the compiler is free to hoist what depends on the lobe only
// (it does, for some variants: compare with eval/). A lower bound, and a measure of
// what precomputing the normalisation would save.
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
void evalDispatch(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  benchmark::DoNotOptimize(v);  // opaque to the optimiser: a run-time variant
  size_t k = 0;
  for (auto _ : state) {
    const T d = mdf::deformedMdf(v, opaqueLobe<T>(), in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T>
void evalDisk(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  benchmark::DoNotOptimize(v);
  size_t k = 0;
  for (auto _ : state) {
    const T d = mdf::deformedMdf(v, opaqueLobe<T>(), in.tilt[k], in.q[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

template <class T, Variant V>
void brdf(benchmark::State& state) {
  const auto& in = inputs<T>();
  mdf::Material<T> m;
  m.variant = V;
  m.f0 = mdf::Vec3<T>(T(0.913), T(0.922), T(0.924));  // aluminium
  size_t k = 0;
  for (auto _ : state) {
    m.lobe = opaqueLobe<T>();
    const mdf::Vec3<T> f = mdf::specularBrdf(m, in.tilt[k], in.l[k], in.v[k]);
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

template <class T, Variant V>
void registerFixed() {
  const std::string name = std::string("eval/") + typeName<T>() + "/" +
                           std::string(mdf::variantName(V));
  benchmark::RegisterBenchmark(name.c_str(), evalFixed<T, V>);
  benchmark::RegisterBenchmark(("eval_hoisted" + name.substr(4)).c_str(), evalHoisted<T, V>);
  benchmark::RegisterBenchmark(("brdf" + name.substr(4)).c_str(), brdf<T, V>);
}

template <class T>
void registerType() {
  registerFixed<T, Variant::Aniso>();
  registerFixed<T, Variant::Nmap>();
  registerFixed<T, Variant::Frame>();
  registerFixed<T, Variant::Mdf>();
  registerFixed<T, Variant::MdfJacobian>();
  registerFixed<T, Variant::Mobius>();
  benchmark::RegisterBenchmark((std::string("eval/") + typeName<T>() + "/loop").c_str(),
                               evalLoop<T>);
  for (Variant v : mdf::kAllVariants) {
    const std::string suffix = std::string(typeName<T>()) + "/" + std::string(mdf::variantName(v));
    benchmark::RegisterBenchmark(("eval_dispatch/" + suffix).c_str(), evalDispatch<T>, v);
    benchmark::RegisterBenchmark(("eval_disk/" + suffix).c_str(), evalDisk<T>, v);
  }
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
