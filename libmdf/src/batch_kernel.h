// The interface between batch.cpp (built for the baseline x86-64 ISA) and the AVX2 kernel
// batch_avx2.cpp (built with -mavx2 -mfma). Plain data only: the kernel includes no libmdf
// or glm header, so that no inline function or template of theirs is compiled with AVX2
// into a COMDAT the linker could pick for the whole program (an illegal instruction on a
// CPU without AVX2, and FMA-contracted arithmetic where the scalar path has none).
#pragma once

#include <cstddef>
#include <cstdint>

namespace mdf::detail {

// The most points one kernel call takes.
inline constexpr size_t kBatchChunk = 256;

template <class T>
struct BatchKernelArgs {
  int variant;        // static_cast<int>(Variant)
  T ex, ey;           // the lobe
  T logNorm;          // log N of the lobe
  T norm;             // std::exp(logNorm), as the scalar path computes it
  T zeroBelow;        // expOrZero's threshold
  T tinyEll;          // kTinyEll<T>
  const T* h;         // n half vectors, 3 T each (Vec3<T>)
  const T* tilt;      // tilts, 4 T each (Tilt<T>: Δ.x, Δ.y, c, nz)
  size_t tiltStride;  // in T: 0 (one tilt for all) or 4
  T* out;             // n results
  uint8_t* rare;      // n flags: 1 where the lane needs the scalar path (out[k] not set)
  size_t n;           // at most kBatchChunk
};

// Returns whether any lane was flagged rare.
bool batchKernelAvx2(const BatchKernelArgs<float>& args);
bool batchKernelAvx2(const BatchKernelArgs<double>& args);

}  // namespace mdf::detail
