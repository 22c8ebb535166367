// PROTOTYPE: times the rewritten variants of proto_variants.h against libmdf's
// deformedMdf in the same run, on the inputs of bench_mdf (bench_inputs.h), and checks
// their accuracy against libmdf evaluated in long double.
//
//   proto_mdf [benchmark flags]   cur/<T>/<variant>   libmdf, lobe opaque (= bench_mdf eval/)
//                                 proto/<T>/<variant> proto_variants.h, lobe terms opaque
//                                 step0/ step1/ step2/: proto with R1-R3 off, R1 on,
//                                 R1+R2 on (proto/ = all on): the gain step by step
//                                 curbrdf/ protobrdf/: the whole specular BRDF on each
//   proto_mdf --accuracy          max relative error of both against long double, on the
//                                 benchmark inputs and on the stiff cases of MATH.md
//                                 section 8; counts of NaN/Inf
#include <benchmark/benchmark.h>

#include <cfloat>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_inputs.h"
#include "mdf/brdf.h"
#include "mdf/variants.h"
#include "proto_variants.h"

namespace {

using mdf::Variant;
using mdfbench::kInputCount;

constexpr Variant kProtoVariants[] = {Variant::Aniso, Variant::Nmap, Variant::Mdf,
                                      Variant::MdfJacobian, Variant::Mobius};

template <class T>
struct ProtoInputs {
  mdfbench::EvalInputs<T> base = mdfbench::makeEvalInputs<T>();
  std::vector<proto::Tilt<T>> tilt;
  ProtoInputs() {
    for (const auto& t : base.tilt) tilt.push_back(proto::Tilt<T>::from(t));
  }
};

template <class T>
const ProtoInputs<T>& inputs() {
  static const ProtoInputs<T> in;
  return in;
}

template <class T>
const char* typeName() {
  return sizeof(T) == sizeof(float) ? "float" : "double";
}

// Both through opaque function pointers to the out-of-line functions (bench_mdf's
// eval/ method): nothing inlined into the loop, nothing hoisted, the variant and the
// lobe (or lobe terms) run-time arguments.
template <class T>
using CurFn = T (*)(Variant, mdf::Lobe<T>, const mdf::Tilt<T>&, mdf::Vec3<T>);
template <class T>
using ProtoFn = T (*)(Variant, const proto::LobeTerms<T>&, const proto::Tilt<T>&, mdf::Vec3<T>);

template <class T>
void cur(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>().base;
  CurFn<T> fn = &mdf::deformedMdf<T>;
  benchmark::DoNotOptimize(fn);
  const mdf::Lobe<T> lobe = mdfbench::kBenchLobe<T>;
  size_t k = 0;
  for (auto _ : state) {
    const T d = fn(v, lobe, in.tilt[k], in.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
}

template <class T, unsigned F = proto::kAll>
void prot(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  ProtoFn<T> fn = &proto::deformed<F, T>;
  benchmark::DoNotOptimize(fn);
  const proto::LobeTerms<T> terms = proto::LobeTerms<T>::from(mdfbench::kBenchLobe<T>);
  size_t k = 0;
  for (auto _ : state) {
    const T d = fn(v, terms, in.tilt[k], in.base.h[k]);
    benchmark::DoNotOptimize(d);
    k = (k + 1) & (kInputCount - 1);
  }
}

// The whole specular BRDF: libmdf's specularBrdf, and the same function written on the
// prototype's variants (the normal from the tilt's stored ñ.z, R7; everything else as
// brdf.h).
template <class T>
struct ProtoMaterial {
  Variant variant;
  proto::LobeTerms<T> lobe;
  mdf::Vec3<T> f0;
};

template <class T>
mdf::Vec3<T> protoBrdf(const ProtoMaterial<T>& m, const proto::Tilt<T>& tilt, mdf::Vec3<T> l,
                       mdf::Vec3<T> v) {
  const mdf::Vec3<T> n(tilt.delta.x, tilt.delta.y, tilt.nz);
  const T nl = glm::dot(n, l);
  const T nv = glm::dot(n, v);
  if (!(nl > T(0)) || !(nv > T(0))) return mdf::Vec3<T>(0);
  const mdf::Vec3<T> sum = l + v;
  const T len = glm::length(sum);
  if (!(len > T(0))) return mdf::Vec3<T>(0);
  const mdf::Vec3<T> h = sum / len;
  const T hk = glm::dot(h, l);
  if (!(hk > T(0))) return mdf::Vec3<T>(0);
  const T d = proto::deformed(m.variant, m.lobe, tilt, h);
  return mdf::schlickFresnel(m.f0, hk) * (d / (T(4) * hk * std::max(nl, nv)));
}

template <class T>
using CurBrdfFn = mdf::Vec3<T> (*)(const mdf::Material<T>&, const mdf::Tilt<T>&, mdf::Vec3<T>,
                                   mdf::Vec3<T>);
template <class T>
using ProtoBrdfFn = mdf::Vec3<T> (*)(const ProtoMaterial<T>&, const proto::Tilt<T>&,
                                     mdf::Vec3<T>, mdf::Vec3<T>);

template <class T>
void curBrdf(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>().base;
  CurBrdfFn<T> fn = &mdf::specularBrdf<T>;
  benchmark::DoNotOptimize(fn);
  const mdf::Material<T> m{v, mdfbench::kBenchLobe<T>, {T(0.913), T(0.922), T(0.924)}};
  size_t k = 0;
  for (auto _ : state) {
    const mdf::Vec3<T> f = fn(m, in.tilt[k], in.l[k], in.v[k]);
    benchmark::DoNotOptimize(f);
    k = (k + 1) & (kInputCount - 1);
  }
}

template <class T>
void protBrdf(benchmark::State& state, Variant v) {
  const auto& in = inputs<T>();
  ProtoBrdfFn<T> fn = &protoBrdf<T>;
  benchmark::DoNotOptimize(fn);
  const ProtoMaterial<T> m{v, proto::LobeTerms<T>::from(mdfbench::kBenchLobe<T>),
                           {T(0.913), T(0.922), T(0.924)}};
  size_t k = 0;
  for (auto _ : state) {
    const mdf::Vec3<T> f = fn(m, in.tilt[k], in.base.l[k], in.base.v[k]);
    benchmark::DoNotOptimize(f);
    k = (k + 1) & (kInputCount - 1);
  }
}

template <class T>
void registerType() {
  for (Variant v : kProtoVariants) {
    std::string suffix = typeName<T>();
    suffix += '/';
    suffix += mdf::variantName(v);
    auto reg = [&](const char* family, auto fn) {
      std::string name = family;
      name += '/';
      name += suffix;
      benchmark::RegisterBenchmark(name.c_str(), fn, v);
    };
    reg("cur", cur<T>);
    reg("proto", prot<T>);
    // Step by step: the structural changes (R5-R7) only, then + R1, + R1 + R2; proto/
    // has R1 + R2 + R3.
    reg("step0", prot<T, 0>);
    reg("step1", prot<T, proto::kR1>);
    reg("step2", prot<T, proto::kR1 | proto::kR2>);
    reg("curbrdf", curBrdf<T>);
    reg("protobrdf", protBrdf<T>);
  }
}

// ---- accuracy ---------------------------------------------------------------------

struct Case {
  mdf::Lobe<double> lobe;
  mdf::Vec2<double> delta;
  mdf::Vec3<double> h;
};

std::vector<Case> accuracyCases() {
  std::vector<Case> cases;
  const auto& in = inputs<double>().base;
  for (size_t k = 0; k < kInputCount; ++k)
    cases.push_back({mdfbench::kBenchLobe<double>, in.tilt[k].delta, in.h[k]});
  // MATH.md section 8: exponents 0 … 1e6, ratios up to 1e4, |Δ| up to 1 - 1e-7 and 0,
  // q at Δ, beside Δ, at the rim, grazing h.
  const mdf::Lobe<double> lobes[] = {{0, 0}, {1, 1}, {200, 10}, {10, 200}, {1e4, 1},
                                     {1e4, 1e4}, {1e6, 1e2}, {1e6, 1e6}};
  const double radii[] = {0, 0.3, 0.9, 0.99, 1 - 1e-4, 1 - 1e-7};
  const double offsets[] = {0, 1e-7, 1e-5, 1e-3, 1e-2, 0.1, 0.5};
  for (const auto& lobe : lobes)
    for (double r : radii)
      for (double a : {0.3, 2.0, 4.0}) {
        const mdf::Vec2<double> d(r * std::cos(a), r * std::sin(a));
        for (double off : offsets)
          for (double b : {0.0, 1.0, 2.5, 4.4}) {
            mdf::Vec2<double> q = d + off * mdf::Vec2<double>(std::cos(b), std::sin(b));
            const double len = std::hypot(q.x, q.y);
            if (len >= 1) q *= (1 - 1e-9) / len;
            const double z = mdf::diskZ(q);
            cases.push_back({lobe, d, {q.x, q.y, z}});
          }
        for (double rim : {1e-3, 1e-6, 1e-9})  // q near the rim, several azimuths
          for (double b : {0.0, 1.3, 2.9, 4.1}) {
            const double s = 1 - rim;
            const mdf::Vec2<double> q(s * std::cos(b), s * std::sin(b));
            cases.push_back({lobe, d, {q.x, q.y, mdf::diskZ(q)}});
          }
      }
  return cases;
}

template <class T>
void accuracyFor(const std::vector<Case>& cases) {
  using LD = long double;
  // Relative errors where the long-double value is a normal number of T well above
  // underflow (1e-30 in float, 1e-290 in double), and separately the count of results
  // that are non-finite.
  const LD floor = sizeof(T) == sizeof(float) ? LD(1e-30) : LD(1e-290);
  std::printf("%-7s %-13s %12s %12s %12s %12s %8s\n", typeName<T>(), "variant", "cur max",
              "proto max", "cur rms", "proto rms", "nonfin");
  for (Variant v : kProtoVariants) {
    LD curMax = 0, protoMax = 0, curSum = 0, protoSum = 0;
    long used = 0, nonFinite = 0;
    for (const Case& c : cases) {
      const mdf::Lobe<T> lobe{T(c.lobe.ex), T(c.lobe.ey)};
      const mdf::Vec2<T> d(T(c.delta.x), T(c.delta.y));
      const mdf::Tilt<T> tilt = mdf::Tilt<T>::fromDelta(d);
      if (!(tilt.c > T(0))) continue;
      // h.z made consistent with the rounded (h.x, h.y) (in long double, then rounded):
      // libmdf's mdf-jacobian and mobius read q.z from (h.x, h.y) and the prototype from
      // h.z, and near the rim or with large exponents an inconsistent pair would be
      // charged to whichever reads the other.
      const T hx = T(c.h.x), hy = T(c.h.y);
      const mdf::Vec3<T> h(hx, hy, T(mdf::diskZ(mdf::Vec2<LD>(LD(hx), LD(hy)))));
      const T a = mdf::deformedMdf(v, lobe, tilt, h);
      const T b = proto::deformed(v, proto::LobeTerms<T>::from(lobe), proto::Tilt<T>::from(tilt), h);
      if (!std::isfinite(a) || !std::isfinite(b)) ++nonFinite;
      // The reference sees exactly the same (rounded) inputs, evaluated in long double.
      const mdf::Lobe<LD> lobeL{LD(lobe.ex), LD(lobe.ey)};
      const mdf::Tilt<LD> tiltL{mdf::Vec2<LD>(LD(d.x), LD(d.y)), LD(tilt.c)};
      const LD ref = mdf::deformedMdf(v, lobeL, tiltL, mdf::Vec3<LD>(LD(h.x), LD(h.y), LD(h.z)));
      if (!(ref > floor)) continue;
      const LD ea = std::abs(LD(a) - ref) / ref, eb = std::abs(LD(b) - ref) / ref;
      if (std::getenv("PROTO_WORST") != nullptr && (eb > protoMax || ea > curMax) && std::max(ea, eb) > 1e-2L)
        std::printf("   worst? ex=%g ey=%g d=(%.9g,%.9g) c=%.3g h=(%.9g,%.9g,%.3g) ref=%.6Le cur=%.6e proto=%.6e\n",
                    double(lobe.ex), double(lobe.ey), double(d.x), double(d.y), double(tilt.c), double(h.x), double(h.y), double(h.z),
                    ref, double(a), double(b));
      curMax = std::max(curMax, ea);
      protoMax = std::max(protoMax, eb);
      curSum += ea * ea;
      protoSum += eb * eb;
      ++used;
    }
    std::printf("%-7s %-13s %12.3Le %12.3Le %12.3Le %12.3Le %8ld   (%ld points)\n", typeName<T>(),
                std::string(mdf::variantName(v)).c_str(), curMax, protoMax,
                std::sqrt(curSum / LD(used)), std::sqrt(protoSum / LD(used)), nonFinite, used);
  }
}

int accuracy() {
  const std::vector<Case> all = accuracyCases();
  const std::vector<Case> bench(all.begin(), all.begin() + kInputCount);
  const std::vector<Case> stiff(all.begin() + kInputCount, all.end());
  std::printf("Relative error against libmdf in long double (same rounded inputs)\n");
  std::printf("\n-- benchmark inputs (ex=200, ey=10, |Δ|<=0.9, h uniform): %zu points\n", bench.size());
  accuracyFor<float>(bench);
  accuracyFor<double>(bench);
  std::printf("\n-- stiff cases (MATH.md section 8): %zu points\n", stiff.size());
  accuracyFor<float>(stiff);
  accuracyFor<double>(stiff);
  // Where float's inputs themselves are ill-conditioned (|Δ| within 1e-4 of 1, h.z below
  // 1e-3, where the rounding of h to float moves z by a large factor; exponents of 1e6)
  // neither libmdf nor the prototype has digits left; the subset without those cases:
  std::vector<Case> moderate;
  for (const Case& c : stiff)
    if (std::hypot(c.delta.x, c.delta.y) <= 0.99 && c.h.z >= 1e-3 && c.lobe.ex <= 1e4 &&
        c.lobe.ey <= 1e4)
      moderate.push_back(c);
  std::printf("\n-- stiff cases with |Δ| <= 0.99, h.z >= 1e-3, e <= 1e4: %zu points\n",
              moderate.size());
  accuracyFor<float>(moderate);
  accuracyFor<double>(moderate);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::strcmp(argv[k], "--accuracy") == 0) return accuracy();
  registerType<float>();
  registerType<double>();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
