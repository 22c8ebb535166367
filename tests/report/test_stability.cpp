// The report's stability sweep (libbake/src/report/stability.h): the floored float-against-double
// measure, and the sweep's numbers on the cases of MATH.md section 8.
#include <gtest/gtest.h>

#include <cmath>

#include "mdf/variants.h"
#include "report/stability.h"

namespace {

TEST(StabilityMeasure, TinyValuesDoNotDominate) {
  // A value 1e-30 of a peak of 1 off by 100%: under the floor, so an absolute error of
  // 1e-30 in units of 1e-6 (the plain relative error would be 1).
  EXPECT_LT(bake::flooredRelativeError(2e-30, 1e-30, 1.0), 1e-20);
  // Above the floor, the plain relative error.
  EXPECT_NEAR(bake::flooredRelativeError(1.001, 1.0, 1.0), 1e-3, 1e-12);
  EXPECT_NEAR(bake::flooredRelativeError(0.5e-3 * 1.01, 0.5e-3, 1.0), 1e-2, 1e-12);
  // Float's zero for a value above the floor is an error of 1.
  EXPECT_DOUBLE_EQ(bake::flooredRelativeError(0.0, 0.25, 1.0), 1.0);
  // At the floor, the two forms meet.
  EXPECT_NEAR(bake::flooredRelativeError(1e-6 * 1.5, 1e-6, 1.0), 0.5, 1e-12);
}

TEST(StabilityMeasure, UlpsOfFloat) {
  // Spacing at 1 is 2^-23; at 3, 2^-22; below FLT_MIN, the subnormal spacing 2^-149.
  EXPECT_DOUBLE_EQ(bake::ulpsOfFloat(1.0 + std::ldexp(1.0, -23), 1.0), 1.0);
  EXPECT_DOUBLE_EQ(bake::ulpsOfFloat(3.0 + std::ldexp(1.0, -21), 3.0), 2.0);
  EXPECT_DOUBLE_EQ(bake::ulpsOfFloat(std::ldexp(3.0, -149), std::ldexp(1.0, -149)), 2.0);
  // A correctly rounded float is within half a spacing.
  const double d = 0.1;
  EXPECT_LE(bake::ulpsOfFloat(double(float(d)), d), 0.5);
}

TEST(StabilitySweep, EveryVariantFiniteAndFloatCloseToDouble) {
  const bake::StabilityReport r = bake::runStabilitySweep();
  ASSERT_EQ(r.variants.size(), mdf::kAllVariants.size());
  for (const bake::VariantStability& v : r.variants) {
    SCOPED_TRACE(v.variant);
    EXPECT_GT(v.cases, 50000u);
    EXPECT_EQ(v.nonFiniteDouble, 0u);
    EXPECT_EQ(v.nonFiniteFloat, 0u);
    EXPECT_EQ(v.floatUnderflow, 0u);
    // Off the rim, float is within 2e-2 of double, floored at 1e-6 of the peak (measured
    // 2026-12-13: 7.0e-3 for nmap and frame at e = 1e6, |Δ| = 1 - 1e-4; 2.1e-3 mdf,
    // 1.8e-3 mdf-jacobian, 9.7e-4 mobius, 1.9e-4 aniso).
    EXPECT_LT(v.worstRelative, 2e-2);
    EXPECT_FALSE(v.worstCase.empty());
    // The rim is reported, not bounded (ill conditioned: stability.h); finite is asked above.
    EXPECT_TRUE(std::isfinite(v.worstRelativeRim));
    std::printf(
        "%-13s worst floored rel %.3g at %s; rim %.3g at %s; worst ulps %.3g; %llu of %llu under "
        "the floor\n",
        v.variant.c_str(), v.worstRelative, v.worstCase.c_str(), v.worstRelativeRim,
        v.worstCaseRim.c_str(), v.worstUlps, (unsigned long long)v.belowFloor,
        (unsigned long long)v.cases);
  }
  for (const bake::WarpStability& w : r.warps) {
    SCOPED_TRACE(w.warp);
    EXPECT_EQ(w.nonFinite, 0u);
    std::printf("%s: fwd(inv) double %.3g, inv(fwd) double %.3g, float %.3g %.3g\n", w.warp.c_str(),
                w.forwardOfInverseDouble, w.inverseOfForwardDouble, w.forwardOfInverseFloat,
                w.inverseOfForwardFloat);
    // The round trips over the disk points of the sweep, |Δ| up to 1 - 1e-7: the warps
    // contract by up to 1 - |Δ| = 1e-7 near the rim, so a round trip through the contracted
    // side is conditioned as eps / 1e-7 (2e-9 in double, 1e-1 in float: float holds Δ to only
    // 6e-8 of 1 there). Bounds a few times the conditioning; the clamp of points outside the
    // disk (0.01 for q = Δ + 1e-2) and a c inconsistent with Δ (2.0 for Möbius) both fail.
    EXPECT_LT(w.forwardOfInverseDouble, 1e-8);
    EXPECT_LT(w.inverseOfForwardDouble, 1e-8);
  }
  EXPECT_EQ(r.brdfNonFinite, 0u);
  EXPECT_EQ(r.brdfBelowHorizonNonZero, 0u);
}

}  // namespace
