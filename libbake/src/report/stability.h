// The stability sweep of the report (MATH.md section 8): every MDF variant, in float and
// in double, on the stiff and extreme cases, and the round trips of the two warps.
//
// Inputs are made float first and the same values are given to both precisions, so
// that "float against double" measures the arithmetic, not the rounding of the inputs
// (at e = 1e6 that rounding alone moves D by 1e-3).
//
// Float against double is measured relative to the value with a floor tied to the lobe's
// peak: |f - d| / max(d, kStabilityFloor · peak), peak = the largest double value of the
// variant over the disk points of the same lobe and Δ (they include q = Δ and q = 0,
// where every variant peaks). A plain |f - d| / d is dominated by values near 1e-30 in
// the tails of sharp lobes, where float's exp() has no digits left and where no pixel
// can see the difference next to the peak; below the floor the error is absolute, in
// units of the floor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bake {

struct VariantStability {
  std::string variant;
  uint64_t cases = 0;
  uint64_t nonFiniteFloat = 0, nonFiniteDouble = 0;  // NaN or Inf results (must be 0)
  // Worst flooredRelativeError over the cases where both are finite and q is off the rim
  // (h.z of q at least kRimZ), and the case that gave it (float's zero for a d above the
  // floor counts, as an error of 1).
  double worstRelative = 0;
  std::string worstCase;
  // The same over the rim cases (h.z of q under kRimZ). There the float evaluation is ill
  // conditioned whatever its form: rounding |q|² (6e-8) moves h.z = sqrt(1 - |q|²) by up
  // to 3.5e-4 near h.z = 0, and D ∝ h.z^e by a factor of (1 + 3.5e-4/h.z)^e.
  double worstRelativeRim = 0;
  std::string worstCaseRim;
  // Worst |f - d| in units of float's spacing at d (ulpsOfFloat), off the rim, d >= the
  // floor.
  double worstUlps = 0;
  uint64_t belowFloor = 0;      // cases whose d is under the floor (absolute error there)
  uint64_t floatUnderflow = 0;  // d >= the floor but float returned 0
};

// The floor of the float-against-double measure, as a fraction of the lobe's peak: a
// value a millionth of the peak is below one 8-bit step of any exposure that shows the
// peak unclipped (1/255 ≈ 4e-3, even after a 100× highlight compression).
inline constexpr double kStabilityFloor = 1e-6;

// The rim of the disk for the sweep: h.z < kRimZ (h within 0.57° of the horizon).
inline constexpr double kRimZ = 1e-2;

// One case of the sweep: a lobe, a tilt and a disk point, all in float (given as they are
// to both precisions, and to the GLSL sweep).
struct SweepCase {
  size_t group;  // cases of one (lobe, Δ) share a group, numbered from 0 in order
  float ex, ey;
  float dx, dy, nz;  // Δ and ñ.z (c = ñ.z²)
  float qx, qy;
};

// The cases of runStabilitySweep, grouped: the lobes are the outer loops (e_x, then e_y),
// and every lobe has the same (Δ, q) points in the same order.
std::vector<SweepCase> stabilitySweepCases();
std::string describeSweepCase(const SweepCase& c);  // "e=(..) |Δ|=.. q=(..)"

// |f - d| / max(|d|, kStabilityFloor · peak); peak > 0.
double flooredRelativeError(double f, double d, double peak);

// |f - d| in units of the spacing of floats at d (2^(e - 23) for d in [2^e, 2^(e+1)),
// the subnormal spacing below FLT_MIN): 0.5 is a correctly rounded float of d.
double ulpsOfFloat(double f, double d);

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

}  // namespace bake
