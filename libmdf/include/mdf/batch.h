// deformedMdf() (variants.h) for many half vectors at once: what a bake or a shading
// loop calls. On a CPU with AVX2 and FMA it evaluates 8 floats or 4 doubles per step
// with SLEEF's vector log and exp (libmdf/src/batch_avx2.cpp); elsewhere, and for the
// rare points the scalar code sends out of line, it calls deformedMdf() itself (and for
// gltf-aniso, which the kernel does not hold, always).
//
// The result is deformedMdf()'s to the rounding of the log and the exp: every other
// operation is the scalar code's, in its order, without fused multiply-adds
// (tests/mdf/robustness_test.cpp, BatchAgreesWithTheScalarPath, states and checks the
// bound). A point's value depends on that point alone, never on n or on its place in
// the batch, so a table baked in batches is the same whatever the thread count. It does
// differ in the last bits between a CPU with AVX2 and one without.
#pragma once

#include <span>

#include "mdf/variants.h"

namespace mdf {

// out[k] = deformedMdf(v, lobe, tilts[k or 0], h[k]). tilts holds one tilt (shared by
// every h) or h.size() of them; out has h.size() entries. Throws std::invalid_argument
// on other sizes.
void deformedMdfBatch(Variant v, const Lobe<float>& lobe, std::span<const Tilt<float>> tilts,
                      std::span<const Vec3<float>> h, std::span<float> out);
void deformedMdfBatch(Variant v, const Lobe<double>& lobe, std::span<const Tilt<double>> tilts,
                      std::span<const Vec3<double>> h, std::span<double> out);

// Whether deformedMdfBatch() runs the vector kernel on this CPU (AVX2 and FMA).
bool batchIsVectorized();

}  // namespace mdf
