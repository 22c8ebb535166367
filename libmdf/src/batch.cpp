// deformedMdfBatch() (batch.h): the dispatch to the AVX2 kernel, built for the baseline
// ISA so that the scalar path here is the same code as everywhere else.
#include "mdf/batch.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "batch_kernel.h"

namespace mdf {

namespace {

// The kernel reads Vec3<T> as 3 T and Tilt<T> as 4 T: Δ.x, Δ.y, c, nz.
template <class T>
constexpr bool kLayoutAsKernelReadsIt = sizeof(Vec3<T>) == 3 * sizeof(T) &&
                                        sizeof(Tilt<T>) == 4 * sizeof(T) &&
                                        offsetof(Tilt<T>, c) == 2 * sizeof(T) &&
                                        offsetof(Tilt<T>, nz) == 3 * sizeof(T);
static_assert(kLayoutAsKernelReadsIt<float> && kLayoutAsKernelReadsIt<double>);

// The kernel works in chunks of this many points, with its rare-lane flags on the stack.
constexpr size_t kChunk = detail::kBatchChunk;

template <class T>
void batch(Variant v, const Lobe<T>& lobe, std::span<const Tilt<T>> tilts,
           std::span<const Vec3<T>> h, std::span<T> out) {
  if (out.size() != h.size() || (tilts.size() != 1 && tilts.size() != h.size()))
    throw std::invalid_argument(
        "deformedMdfBatch: out must have h.size() entries, tilts 1 or h.size()");
  const size_t n = h.size();
  const bool shared = tilts.size() == 1;
  auto tiltAt = [&](size_t k) -> const Tilt<T>& { return tilts[shared ? 0 : k]; };
  // The kernel holds the Ashikhmin–Shirley variants; gltf-aniso takes the scalar path.
  if (!batchIsVectorized() || v == Variant::GltfAniso) {
    for (size_t k = 0; k < n; ++k) out[k] = deformedMdf(v, lobe, tiltAt(k), h[k]);
    return;
  }
  std::array<uint8_t, kChunk> rare;
  detail::BatchKernelArgs<T> args{};
  args.variant = static_cast<int>(v);
  args.ex = lobe.ex, args.ey = lobe.ey, args.logNorm = lobe.logNorm;
  args.norm = std::exp(lobe.logNorm);
  args.zeroBelow = kExpZeroBelow<T>;
  args.tinyEll = detail::kTinyEll<T>;
  args.tiltStride = shared ? 0 : 4;
  args.rare = rare.data();
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t count = std::min(kChunk, n - first);
    args.h = &h[first].x;
    args.tilt = &tiltAt(first).delta.x;
    args.out = out.data() + first;
    args.n = count;
    if (!detail::batchKernelAvx2(args)) continue;
    for (size_t k = 0; k < count; ++k)
      if (rare[k]) out[first + k] = deformedMdf(v, lobe, tiltAt(first + k), h[first + k]);
  }
}

}  // namespace

bool batchIsVectorized() {
  static const bool vectorized = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return vectorized;
}

void deformedMdfBatch(Variant v, const Lobe<float>& lobe, std::span<const Tilt<float>> tilts,
                      std::span<const Vec3<float>> h, std::span<float> out) {
  batch(v, lobe, tilts, h, out);
}
void deformedMdfBatch(Variant v, const Lobe<double>& lobe, std::span<const Tilt<double>> tilts,
                      std::span<const Vec3<double>> h, std::span<double> out) {
  batch(v, lobe, tilts, h, out);
}

}  // namespace mdf
