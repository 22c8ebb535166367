#include "report/stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <numbers>

#include "mdf/brdf.h"
#include "mdf/variants.h"
#include "mdf/warp.h"

namespace bake {

namespace {

using Case = SweepCase;

const double kExponents[] = {0, 1, 10, 100, 1e3, 1e4, 1e6};
const double kRadii[] = {0, 1e-7, 0.3, 0.7, 0.99, 1 - 1e-4, 1 - 1e-7};
const double kAngles[] = {0, 0.7, std::numbers::pi / 2, 2.5};

// The disk points of one Δ: at Δ, beside it, on and next to the rim, a grid.
std::vector<std::pair<float, float>> diskPoints(float dx, float dy) {
  std::vector<std::pair<float, float>> q;
  q.push_back({dx, dy});
  for (double e : {1e-7, 1e-4, 1e-2}) {
    q.push_back({float(dx + e), dy});
    q.push_back({dx, float(dy - e)});
  }
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * std::numbers::pi * k / 8 + 0.1;
    for (double r : {1.0, 1 - 1e-7, 1 - 1e-4, 0.999}) {
      const float x = float(r * std::cos(a)), y = float(r * std::sin(a));
      if (double(x) * x + double(y) * y <= 1) q.push_back({x, y});
    }
  }
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) {
      const float x = float(i / 3.5), y = float(j / 3.5);
      if (double(x) * x + double(y) * y <= 1) q.push_back({x, y});
    }
  return q;
}

template <class T>
T evaluate(mdf::Variant v, const Case& c) {
  const mdf::Lobe<T> lobe{T(c.ex), T(c.ey)};
  const mdf::Tilt<T> tilt{mdf::Vec2<T>(T(c.dx), T(c.dy)), T(c.nz) * T(c.nz)};
  return mdf::deformedMdf(v, lobe, tilt, mdf::Vec2<T>(T(c.qx), T(c.qy)));
}

std::string describe(const Case& c) {
  return fmt::format("e=({:g},{:g}) |Δ|={:.9g} q=({:.9g},{:.9g})", c.ex, c.ey,
                     std::hypot(double(c.dx), double(c.dy)), c.qx, c.qy);
}

template <class T>
void roundTrips(const Case& c, bool mobius, double& fi, double& iof, uint64_t& nonFinite) {
  // The warps are inverse to each other for c = 1 - |Δ|² (warp.h): fromDelta gives that c.
  // The c of a stored ñ.z (c.nz²) is off by up to 40% at |Δ| = 1 - 1e-7 (the float Δ's own
  // rounding), which measured the difference between two tilts, not the round trip.
  const mdf::Tilt<T> tilt = mdf::Tilt<T>::fromDelta(mdf::Vec2<T>(T(c.dx), T(c.dy)));
  const mdf::Vec2<T> q(T(c.qx), T(c.qy));
  mdf::Vec2<T> a, b;
  if (mobius) {
    a = mdf::mobiusWarp(mdf::inverseMobiusWarp(q, tilt), tilt);
    b = mdf::inverseMobiusWarp(mdf::mobiusWarp(q, tilt), tilt);
  } else {
    a = mdf::radialWarp(mdf::inverseRadialWarp(q, tilt).p, tilt);
    b = mdf::inverseRadialWarp(mdf::radialWarp(q, tilt), tilt).p;
  }
  const double ea = std::hypot(double(a.x) - c.qx, double(a.y) - c.qy);
  const double eb = std::hypot(double(b.x) - c.qx, double(b.y) - c.qy);
  if (!std::isfinite(ea) || !std::isfinite(eb)) {
    ++nonFinite;
    return;
  }
  fi = std::max(fi, ea);
  iof = std::max(iof, eb);
}

}  // namespace

std::vector<SweepCase> stabilitySweepCases() {
  std::vector<SweepCase> cases;
  size_t groups = 0;
  for (double ex : kExponents)
    for (double ey : kExponents)
      for (double r : kRadii)
        for (double a : kAngles) {
          if (r == 0 && a != 0) continue;
          const float dx = float(r * std::cos(a)), dy = float(r * std::sin(a));
          // ñ.z from the exact radius in double (the normal map stores ñ, not c).
          const float nz = float(std::sqrt((1 - r) * (1 + r)));
          if (!(nz > 0)) continue;
          for (auto [qx, qy] : diskPoints(dx, dy))
            cases.push_back({groups, float(ex), float(ey), dx, dy, nz, qx, qy});
          ++groups;
        }
  return cases;
}

std::string describeSweepCase(const SweepCase& c) {
  return describe(c);
}

double flooredRelativeError(double f, double d, double peak) {
  return std::abs(f - d) / std::max(std::abs(d), kStabilityFloor * peak);
}

double ulpsOfFloat(double f, double d) {
  const double a = std::abs(d);
  // The spacing of floats around d: 2^(exponent - 23), at least the subnormal spacing.
  const double spacing =
      a >= double(FLT_MIN) ? std::ldexp(1.0, std::ilogb(a) - 23) : double(FLT_TRUE_MIN);
  return std::abs(f - d) / spacing;
}

namespace {

// One variant over the cases: float against double, floored by the peak of each group.
VariantStability variantStability(mdf::Variant v, const std::vector<Case>& cases, size_t groups) {
  VariantStability s;
  s.variant = std::string(mdf::variantName(v));
  std::vector<double> values(cases.size());
  std::vector<double> peak(groups, 0.0);
  for (size_t k = 0; k < cases.size(); ++k) {
    values[k] = evaluate<double>(v, cases[k]);
    if (std::isfinite(values[k])) peak[cases[k].group] = std::max(peak[cases[k].group], values[k]);
  }
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    ++s.cases;
    const double d = values[k];
    const float f = evaluate<float>(v, c);
    if (!std::isfinite(d)) ++s.nonFiniteDouble;
    if (!std::isfinite(f)) ++s.nonFiniteFloat;
    if (!std::isfinite(d) || !std::isfinite(f) || !(peak[c.group] > 0)) continue;
    const double floor = kStabilityFloor * peak[c.group];
    if (std::abs(d) < floor) ++s.belowFloor;
    const double rel = flooredRelativeError(f, d, peak[c.group]);
    // The rim: h.z of q (in double, from the float q) under kRimZ.
    const double qz2 = 1 - (double(c.qx) * c.qx + double(c.qy) * c.qy);
    if (qz2 < kRimZ * kRimZ) {
      if (rel > s.worstRelativeRim) {
        s.worstRelativeRim = rel;
        s.worstCaseRim = describe(c) + fmt::format(" D={:.3g} peak={:.3g}", d, peak[c.group]);
      }
      continue;
    }
    if (std::abs(d) >= floor) {
      if (f == 0) ++s.floatUnderflow;
      s.worstUlps = std::max(s.worstUlps, ulpsOfFloat(f, d));
    }
    if (rel > s.worstRelative) {
      s.worstRelative = rel;
      s.worstCase = describe(c) + fmt::format(" D={:.3g} peak={:.3g}", d, peak[c.group]);
    }
  }
  return s;
}

// The round trips of one warp (radial T, or mobius M) over the lobe-free cases.
WarpStability warpStability(bool mobius, const std::vector<Case>& cases) {
  WarpStability w;
  w.warp = mobius ? "mobius M" : "radial T";
  double worst = -1;
  for (const Case& c : cases) {
    if (c.ex != 0 || c.ey != 0) continue;  // the warps do not depend on the lobe
    // The points beside Δ that fall outside the disk (Δ + 1e-2 at |Δ| near 1) are inputs
    // to the variants' guards, not to the warps, which map the disk onto itself (and
    // clamp): not counted either.
    if (double(c.qx) * c.qx + double(c.qy) * c.qy > 1) continue;
    ++w.cases;
    double fi = 0, iof = 0;
    roundTrips<double>(c, mobius, w.forwardOfInverseDouble, w.inverseOfForwardDouble, w.nonFinite);
    roundTrips<float>(c, mobius, fi, iof, w.nonFinite);
    w.forwardOfInverseFloat = std::max(w.forwardOfInverseFloat, fi);
    w.inverseOfForwardFloat = std::max(w.inverseOfForwardFloat, iof);
    if (iof > worst) {
      worst = iof;
      w.worstCase = describe(c);
    }
  }
  return w;
}

// The BRDF with l or v at and below the horizon: 0, never NaN (gltf-aniso: 0 for l there;
// it shades v there as the extension's sample implementation does, MATH.md section 11).
void brdfHorizon(const std::vector<Case>& cases, StabilityReport& out) {
  for (const Case& c : cases) {
    if (c.qx != c.dx || c.qy != c.dy) continue;  // one q per (lobe, Δ)
    for (mdf::Variant v : mdf::kAllVariants) {
      const mdf::Material<double> m{v, {c.ex, c.ey}, {0.9, 0.9, 0.9}};
      const mdf::Tilt<double> tilt{mdf::Vec2<double>(c.dx, c.dy), double(c.nz) * c.nz};
      for (double lz : {-0.5, -1e-9, 0.0, 1e-9, 0.3})
        for (double vz : {-0.2, 0.0, 1e-7, 0.8}) {
          const mdf::Vec3<double> l = glm::normalize(mdf::Vec3<double>(0.6, 0.2, lz));
          const mdf::Vec3<double> vv = glm::normalize(mdf::Vec3<double>(-0.5, 0.1, vz));
          const mdf::Vec3<double> f = mdf::specularBrdf(m, tilt, l, vv);
          ++out.brdfCases;
          if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
            ++out.brdfNonFinite;
          const mdf::Vec3<double> n = tilt.normal();
          const bool below =
              glm::dot(n, l) <= 0 || (v != mdf::Variant::GltfAniso && glm::dot(n, vv) <= 0);
          if (below && (f.x != 0 || f.y != 0 || f.z != 0)) ++out.brdfBelowHorizonNonZero;
        }
    }
  }
}

}  // namespace

StabilityReport runStabilitySweep() {
  const auto t0 = std::chrono::steady_clock::now();
  StabilityReport out;
  const std::vector<Case> cases = stabilitySweepCases();
  const size_t groups = cases.empty() ? 0 : cases.back().group + 1;
  for (mdf::Variant v : mdf::kAllVariants)
    out.variants.push_back(variantStability(v, cases, groups));
  for (bool mobius : {false, true}) out.warps.push_back(warpStability(mobius, cases));
  brdfHorizon(cases, out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.description = fmt::format(
      "{} cases per variant: exponents e_x, e_y in {{0, 1, 10, 100, 1e3, 1e4, 1e6}} (all pairs: "
      "ratios up to 1e6), "
      "|Δ| in {{0, 1e-7, 0.3, 0.7, 0.99, 1-1e-4, 1-1e-7}} at 4 angles, q at Δ, 1e-7/1e-4/1e-2 "
      "beside it, on the rim "
      "and 1e-7/1e-4/1e-3 inside it at 8 angles, and a 7×7 grid of the disk. Inputs rounded to "
      "float first, the same "
      "values given to both precisions. Float against double: |f − d| / max(d, {:g} · peak), peak "
      "the largest "
      "double value of the variant for the same lobe and Δ (over these disk points, which include "
      "q = Δ and q = 0); "
      "the rim (h.z of q under {:g}), where float is ill conditioned whatever its form (rounding "
      "|q|² moves h.z "
      "by up to 3.5e-4), in its own column; ulps: |f − d| in units of float's spacing at d, off "
      "the rim, d above "
      "the floor.",
      cases.size(), kStabilityFloor, kRimZ);
  return out;
}

}  // namespace bake
