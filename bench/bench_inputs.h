// Fixed, pre-generated inputs shared by the libmdf benchmarks: realistic half vectors,
// tilts and lobes, drawn once from a fixed seed so that every run (and every variant)
// evaluates the same points and the compiler cannot fold the loop.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "mdf/variants.h"

namespace mdfbench {

// A power of two, so that the benchmarks cycle through the set with a mask. 4096
// (h, tilt) pairs are 4096 · 6 · 8 B = 192 KiB in double: L2-resident, like the
// streaming access of a bake or a render.
inline constexpr size_t kInputCount = 4096;
inline constexpr double kMaxTilt = 0.9;

// The lobe of the brushed-metal cases (e_x = 200, e_y = 10).
template <class T>
inline const mdf::Lobe<T> kBenchLobe{T(200), T(10)};

template <class T>
struct EvalInputs {
  std::vector<mdf::Vec3<T>> h;     // unit, upper hemisphere, base tangent frame
  std::vector<mdf::Vec2<T>> q;     // (h.x, h.y): the disk entry point the LUT uses
  std::vector<mdf::Tilt<T>> tilt;  // |Δ| <= kMaxTilt, uniform over that disk
  std::vector<mdf::Vec3<T>> l, v;  // light and view, uniform over the upper
                                   // hemisphere (for the full BRDF)
};

// h (and l, v) uniform over the solid angle of the upper hemisphere; Δ uniform over the
// disk of radius kMaxTilt. Generated in double and rounded, so float and double see the same
// points (to rounding).
template <class T>
EvalInputs<T> makeEvalInputs(uint64_t seed = 20240601) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  EvalInputs<T> in;
  in.h.reserve(kInputCount);
  in.q.reserve(kInputCount);
  in.tilt.reserve(kInputCount);
  const double twoPi = 2 * mdf::kPi<double>;
  for (size_t k = 0; k < kInputCount; ++k) {
    const double z = uni(rng), phi = twoPi * uni(rng);
    const double s = std::sqrt((1 - z) * (1 + z));
    const mdf::Vec3<double> h(s * std::cos(phi), s * std::sin(phi), z);
    const double r = kMaxTilt * std::sqrt(uni(rng)), psi = twoPi * uni(rng);
    const mdf::Vec2<double> d(r * std::cos(psi), r * std::sin(psi));
    in.h.emplace_back(T(h.x), T(h.y), T(h.z));
    in.q.emplace_back(T(h.x), T(h.y));
    in.tilt.push_back(mdf::Tilt<T>::fromDelta(mdf::Vec2<T>(T(d.x), T(d.y))));
  }
  for (auto* dirs : {&in.l, &in.v}) {
    dirs->reserve(kInputCount);
    for (size_t k = 0; k < kInputCount; ++k) {
      const double z = uni(rng), phi = twoPi * uni(rng);
      const double s = std::sqrt((1 - z) * (1 + z));
      dirs->emplace_back(T(s * std::cos(phi)), T(s * std::sin(phi)), T(z));
    }
  }
  return in;
}

}  // namespace mdfbench
