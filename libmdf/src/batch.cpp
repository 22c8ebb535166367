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

// The kernel reads Vec3<T> and Tilt<T> as arrays of T.
static_assert(sizeof(Vec3<float>) == 3 * sizeof(float) &&
              sizeof(Vec3<double>) == 3 * sizeof(double));
static_assert(sizeof(Tilt<float>) == 4 * sizeof(float) &&
              sizeof(Tilt<double>) == 4 * sizeof(double));
static_assert(offsetof(Tilt<double>, c) == 2 * sizeof(double) &&
              offsetof(Tilt<double>, nz) == 3 * sizeof(double));

// The kernel works in chunks of this many points, with its rare-lane flags on the stack.
constexpr size_t kChunk = detail::kBatchChunk;

template <class T>
void batch(Variant v, const Lobe<T>& lobe, std::span<const Tilt<T>> tilts,
           std::span<const Vec3<T>> h, std::span<T> out) {
  if (out.size() != h.size() || (tilts.size() != 1 && tilts.size() != h.size()))
    throw std::invalid_argument(
        "deformedMdfBatch: out must have h.size() entries and tilts 1 or "
        "h.size()");
  const size_t n = h.size();
  const bool shared = tilts.size() == 1;
  auto tiltAt = [&](size_t k) -> const Tilt<T>& { return tilts[shared ? 0 : k]; };
  if (!batchIsVectorized()) {
    for (size_t k = 0; k < n; ++k) out[k] = deformedMdf(v, lobe, tiltAt(k), h[k]);
    return;
  }
  std::array<uint8_t, kChunk> rare;
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t count = std::min(kChunk, n - first);
    const detail::BatchKernelArgs<T> args{static_cast<int>(v),
                                          lobe.ex,
                                          lobe.ey,
                                          lobe.logNorm,
                                          std::exp(lobe.logNorm),
                                          kExpZeroBelow<T>,
                                          detail::kTinyEll<T>,
                                          &h[first].x,
                                          &tiltAt(first).delta.x,
                                          shared ? size_t(0) : size_t(4),
                                          out.data() + first,
                                          rare.data(),
                                          count};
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
