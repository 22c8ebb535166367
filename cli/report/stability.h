// The stability sweep of the report (MATH.md section 8): every MDF variant, in float and
// in double, on the stiff and extreme cases, and the round trips of the two warps.
//
// Inputs are made float first and the same values are given to both precisions, so
// that "float against double" measures the arithmetic, not the rounding of the inputs
// (at e = 1e6 that rounding alone moves D by 1e-3).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cli {

struct VariantStability {
  std::string variant;
  uint64_t cases = 0;
  uint64_t nonFiniteFloat = 0, nonFiniteDouble = 0;  // NaN or Inf results (must be 0)
  // Worst |f - d| / d over the cases where double's value d is a normal float
  // (1e-30 < d < 1e30; below, float underflows by design) and the case that gave it.
  double worstRelative = 0;
  std::string worstCase;
  uint64_t floatUnderflow = 0;  // d > 1e-30 but float returned 0
};

struct WarpStability {
  std::string warp;  // "radial T" or "mobius M"
  uint64_t cases = 0;
  uint64_t nonFinite = 0;
  // Worst |T(T⁻¹(q)) - q| and |T⁻¹(T(p)) - p|, disk units, per precision.
  double forwardOfInverseDouble = 0, inverseOfForwardDouble = 0;
  double forwardOfInverseFloat = 0, inverseOfForwardFloat = 0;
  std::string worstCase;  // of the float inverse-of-forward
};

struct StabilityReport {
  std::vector<VariantStability> variants;
  std::vector<WarpStability> warps;
  uint64_t brdfCases = 0, brdfNonFinite = 0, brdfBelowHorizonNonZero = 0;
  double seconds = 0;
  std::string description;  // the sweep, in words (for report.md)
};

// Exponents 0 to 1e6 (ratios to 1e4 and beyond), |Δ| from 0 to 1 - 1e-7 at four angles,
// q at Δ, beside it, on and next to the rim, and on a grid of the disk; the BRDF with l
// or v at and below the horizon. Deterministic; well under a second.
StabilityReport runStabilitySweep();

}  // namespace cli
