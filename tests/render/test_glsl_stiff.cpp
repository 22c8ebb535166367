// The GLSL mirror of libmdf (shaders/mdf.glsl) on the stiff inputs of MATH.md section 8
// and at the switch point of its series (section 2), point by point: a fragment shader
// evaluates mdf.glsl's functions for a list of (h, ñ) given in float textures, one texel
// per point, for one lobe (e_x, e_y) per draw, into a float texture; libmdf evaluates the
// same float inputs in float and in double. On every compiled-in backend:
//
//  - every GLSL value is finite and >= 0 (D) or finite (L(u) where z > 0, log D where
//    D > 0);
//  - L(u) = log(z)/u (mdf::logZOverU) within kSeriesTolerance of double on both sides of
//    kSeriesSwitch, and log D within kLogTolerance·(1 + |log D|);
//  - |D_glsl - D_double| <= kRelTolerance·D_double + kNoiseFactor·noise + kAbsFloor, where
//    noise is how much D_double itself moves when the float inputs (h, ñ) move by up to
//    kUlps ulps: a backward-stable float evaluation can do no better at a point whose
//    value a few ulps of input change (h·ñ or |q| within rounding of the edge of the
//    support, a lobe squeezed against the rim). Where noise <= 1e-4·D ("well
//    conditioned": 36-63% of the points, by variant) the error must be within
//    kRelTolerance alone.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "gl/glsl_points.h"
#include "gl_test_support.h"
#include "mdf/variants.h"

namespace {

using mdf::Variant;
using render::GlBackend;

// D relative to libmdf double. The inputs reach exponents 1e4 with |log D - log N| up
// to ~80 (D/D_max down to 1e-35), where a relative error ε of the float arithmetic in the
// exponent becomes 80ε in D. Measured worst, well conditioned: 1.9e-4 (nmap at e = 1e4,
// |Δ| = 1 - 1e-7); the GLSL before it mirrored libmdf's stable forms gave 1.6e-3 (nmap),
// 2 (mdf-jacobian at the rim) and 4e48 (mobius at |Δ| = 1 - 1e-7).
constexpr double kRelTolerance = 5e-4;
// The input noise: D_double over input changes of up to kUlps ulps, counted kNoiseFactor
// times; kAbsFloor for D that underflows in float.
constexpr double kUlps = 4;
constexpr double kNoiseFactor = 2;
constexpr double kAbsFloor = 1e-30;
// L(u) = 0.5 log1p(-u)/u, relative, on both sides of the series switch.
constexpr double kSeriesTolerance = 3e-6;
// log D (mdf::logAnisoMdf), absolute error per unit of (1 + |log D|).
constexpr double kLogTolerance = 3e-6;

// The switch of mdf.glsl's logZOverU between its series and log(z)/u.
constexpr float kSeriesSwitch = 0.1f;

struct Point {
  mdf::Vec3<float> h, n;  // half vector and perturbed normal, base tangent frame
  std::string what;
};

struct Lobe {
  float ex, ey;
};

const std::vector<Lobe>& lobes() {
  static const std::vector<Lobe> l = {{0, 0},    {1, 1},    {10, 10},     {100, 10}, {1000, 1000},
                                      {1e4f, 1}, {1, 1e4f}, {1e4f, 1e4f}, {60, 8}};
  return l;
}

mdf::Vec3<float> unitFloat(mdf::Vec3<double> v) {
  v = glm::normalize(v);
  return mdf::Vec3<float>(float(v.x), float(v.y), float(v.z));
}

// A normal of tilt |Δ| = r at angle a: (Δ, sqrt((1 - r)(1 + r))), rounded to float.
mdf::Vec3<float> normalOfTilt(double r, double a) {
  return mdf::Vec3<float>(float(r * std::cos(a)), float(r * std::sin(a)),
                          float(std::sqrt((1 - r) * (1 + r))));
}

// The unit vector over disk point q (double), rounded to float; q outside the disk is put
// on the circle.
mdf::Vec3<float> overDisk(mdf::Vec2<double> q) {
  const double r = std::hypot(q.x, q.y);
  if (r > 1) q /= r;
  return mdf::Vec3<float>(float(q.x), float(q.y), float(mdf::diskZ(q)));
}

// The image of disk point p (the preimage of the lobe's argument) under the variant's
// forward map, in double: where the variant evaluates D at p.
mdf::Vec3<float> forward(Variant v, mdf::Vec3<float> nf, mdf::Vec2<double> p) {
  const auto tilt = mdf::Tilt<double>::fromNormal(mdf::Vec3<double>(nf));
  switch (v) {
    case Variant::Aniso:
      return overDisk(p);
    case Variant::Nmap:
    case Variant::Frame:
    case Variant::GltfAniso: {
      const auto f = mdf::ShadingFrame<double>::fromTilt(tilt);
      return unitFloat(f.toBase(mdf::diskToHemisphere(p)));
    }
    case Variant::Mdf:
    case Variant::MdfJacobian:
      return overDisk(mdf::radialWarp(p, tilt));
    case Variant::Mobius:
      return overDisk(mdf::mobiusWarp(p, tilt));
  }
  return {};
}

// The points for variant v: preimages on a polar grid (radii from 0 to the rim, including
// both sides of the series switch |p|² = kSeriesSwitch) mapped forward, q = Δ and q a few
// ulps beside it, q on the rim towards and away from Δ, and h at grazing angles; for tilts
// from 0 to |Δ| = 1 - 1e-7 and one of 1e-20.
std::vector<Point> pointsFor(Variant v) {
  std::vector<Point> pts;
  const double sw = kSeriesSwitch;
  const std::vector<double> radii = {0,
                                     1e-4,
                                     0.01,
                                     0.1,
                                     std::sqrt(sw * (1 - 1e-5)),
                                     std::sqrt(double(std::nextafter(kSeriesSwitch, 0.0f))),
                                     std::sqrt(sw),
                                     std::sqrt(double(std::nextafter(kSeriesSwitch, 1.0f))),
                                     std::sqrt(sw * (1 + 1e-5)),
                                     0.5,
                                     0.9,
                                     0.99,
                                     0.9999,
                                     1 - 1e-6,
                                     1};
  const std::vector<double> tilts = {0,    1e-20, 0.05,     0.3,      0.6,     0.9,
                                     0.99, 0.999, 1 - 1e-4, 1 - 1e-5, 1 - 1e-7};
  for (double r : tilts)
    for (double ta : {0.4, 2.5, -1.3}) {
      if (r == 0 && ta != 0.4) continue;
      const mdf::Vec3<float> n = normalOfTilt(r, ta);
      const std::string tw = fmt::format("|Δ|={:.8g}@{}", r, ta);
      for (double pr : radii)
        for (int k = 0; k < 8; ++k) {
          const double a = 0.3 + k * M_PI / 4;
          pts.push_back({forward(v, n, {pr * std::cos(a), pr * std::sin(a)}), n,
                         fmt::format("{} p=({:.9g}, {:.3f})", tw, pr, a)});
        }
      // q = Δ, and q one and a few float ulps beside Δ.
      const mdf::Vec2<float> d(n.x, n.y);
      for (float k : {0.0f, 1.0f, 4.0f, -3.0f}) {
        const mdf::Vec2<float> q(d.x + k * std::max(std::abs(d.x), 1e-30f) * 6e-8f, d.y);
        pts.push_back({overDisk(mdf::Vec2<double>(q)), n, fmt::format("{} q=Δ+{}ulp", tw, k)});
      }
      // q on the rim towards Δ, away from it and across (h.z = 0 exactly).
      const double da = r > 0 ? ta : 0;
      for (double a : {da, da + M_PI, da + M_PI / 2, da + 1e-3}) {
        const mdf::Vec3<float> h(float(std::cos(a)), float(std::sin(a)), 0.0f);
        pts.push_back({h, n, fmt::format("{} rim@{:.4f}", tw, a)});
        pts.push_back({unitFloat({std::cos(a), std::sin(a), 1e-4}), n,
                       fmt::format("{} grazing@{:.4f}", tw, a)});
      }
    }
  return pts;
}

// How far D_double moves over input changes of up to kUlps ulps (deterministic signs).
double inputNoise(Variant v, const mdf::Lobe<double>& lobe, mdf::Vec3<float> h, mdf::Vec3<float> n,
                  double d64) {
  double noise = 0;
  const double step = kUlps * std::ldexp(1.0, -24);
  for (int k = 0; k < 8; ++k) {
    mdf::Vec3<double> hp(h), np(n);
    for (int c = 0; c < 3; ++c) {
      const double sh = ((k >> c) & 1) ? 1 : -1, sn = (((k * 5 + 3) >> c) & 1) ? 1 : -1;
      hp[c] *= 1 + sh * step * (0.5 + 0.5 * ((k + c) & 1));
      np[c] *= 1 + sn * step * (0.5 + 0.5 * ((k + c + 1) & 1));
    }
    if (np.z <= 0) continue;
    noise = std::max(
        noise, std::abs(mdf::deformedMdf(v, lobe, mdf::Tilt<double>::fromNormal(np), hp) - d64));
  }
  return noise;
}

struct Worst {
  double err = 0;
  std::string where;
  void add(double e, const std::string& w) {
    if (e > err) err = e, where = w;
  }
};

class GlslStiff : public ::testing::TestWithParam<std::tuple<GlBackend, Variant>> {};

TEST_P(GlslStiff, FiniteAndCloseToDoubleOnStiffInputs) {
  const auto [backend, variant] = GetParam();
  MDF_GL_CONTEXT_OR_SKIP(ctx, backend);
  const std::vector<Point> pts = pointsFor(variant);
  std::vector<mdf::Vec3<float>> hs, ns;
  for (const Point& p : pts) hs.push_back(p.h), ns.push_back(p.n);
  render::GlslPointEvaluator eval(ctx->gl(), hs, ns);

  Worst relWell, relCpuWell, bound, series, logD;
  long wellConditioned = 0, total = 0, nonFinite = 0, switchBelow = 0, switchAbove = 0;
  std::string firstNonFinite;
  for (const Lobe& lobe : lobes()) {
    const std::vector<float> out = eval.evaluate(variant, lobe.ex, lobe.ey);
    const mdf::Lobe<float> lf{lobe.ex, lobe.ey};
    const mdf::Lobe<double> ld{lobe.ex, lobe.ey};
    for (size_t k = 0; k < pts.size(); ++k) {
      const Point& pt = pts[k];
      const std::string where = fmt::format("e=({}, {}) {} h=({:.9g}, {:.9g}, {:.9g})", lobe.ex,
                                            lobe.ey, pt.what, pt.h.x, pt.h.y, pt.h.z);
      const float g = out[k * 4], gL = out[k * 4 + 1], gLog = out[k * 4 + 2];
      const mdf::Vec3<double> hd(pt.h), nd(pt.n);
      const double d64 = mdf::deformedMdf(variant, ld, mdf::Tilt<double>::fromNormal(nd), hd);
      const double d32 = mdf::deformedMdf(variant, lf, mdf::Tilt<float>::fromNormal(pt.n), pt.h);
      if (!std::isfinite(g) || g < 0) {
        if (nonFinite++ == 0) firstNonFinite = fmt::format("D = {} at {}", g, where);
        continue;
      }
      const double noise = inputNoise(variant, ld, pt.h, pt.n, d64);
      const double err = std::abs(g - d64);
      bound.add(err / (kRelTolerance * d64 + kNoiseFactor * noise + kAbsFloor), where);
      ++total;
      if (d64 > 1e-30 && noise <= 1e-4 * d64) {
        relWell.add(err / d64, where);
        relCpuWell.add(std::abs(d32 - d64) / d64, where);
        ++wellConditioned;
      }
      // The series switch and log D, on the aniso points only (h itself is the argument).
      if (variant != Variant::Aniso) continue;
      const double u = double(pt.h.x) * pt.h.x + double(pt.h.y) * pt.h.y;
      if (pt.h.z > 0 && !std::isfinite(gL)) {
        if (nonFinite++ == 0) firstNonFinite = fmt::format("L = {} at {}", gL, where);
        continue;
      }
      if (u > 0 && u < 0.9) {  // beyond, L depends on z, which float rounding decouples from u
        // The reference of the form the GLSL takes on its side of the switch: the series
        // depends on u alone, log(z)/u on z (which float rounding decouples from u).
        const float uf = pt.h.x * pt.h.x + pt.h.y * pt.h.y;
        const double l64 =
            uf < kSeriesSwitch ? 0.5 * std::log1p(-u) / u : std::log(double(pt.h.z)) / u;
        series.add(std::abs(gL - l64) / std::abs(l64), where);
        if (std::abs(u / kSeriesSwitch - 1) < 1e-4)
          (uf < kSeriesSwitch ? switchBelow : switchAbove)++;
      }
      const double log64 = mdf::logAnisoMdf(ld, hd.x, hd.y, hd.z);
      if (std::isfinite(log64) && log64 > -80 && pt.h.z > 0) {
        if (!std::isfinite(gLog)) {
          if (nonFinite++ == 0) firstNonFinite = fmt::format("log D = {} at {}", gLog, where);
          continue;
        }
        logD.add(std::abs(gLog - log64) / (1 + std::abs(log64)), where);
      }
    }
  }
  std::printf(
      "[glsl-stiff] backend=%s variant=%s: %zu points x %zu lobes; well conditioned %ld of %ld: D "
      "rel "
      "GLSL %.3g (%s), libmdf float %.3g; all points: error / bound %.3g (%s)\n",
      std::string(render::glBackendName(backend)).c_str(),
      std::string(mdf::variantName(variant)).c_str(), pts.size(), lobes().size(), wellConditioned,
      total, relWell.err, relWell.where.c_str(), relCpuWell.err, bound.err, bound.where.c_str());
  if (variant == Variant::Aniso)
    std::printf(
        "[glsl-stiff] backend=%s L(u) rel %.3g (%s), %ld below / %ld above the switch; log D %.3g "
        "(%s)\n",
        std::string(render::glBackendName(backend)).c_str(), series.err, series.where.c_str(),
        switchBelow, switchAbove, logD.err, logD.where.c_str());
  EXPECT_EQ(nonFinite, 0) << firstNonFinite;
  EXPECT_GT(wellConditioned, total / 4)
      << "a quarter of the points at least are well conditioned, or the point "
         "set is wrong";
  EXPECT_LE(relWell.err, kRelTolerance) << relWell.where;
  EXPECT_LE(bound.err, 1.0) << bound.where;
  if (variant == Variant::Aniso) {
    EXPECT_GT(switchBelow, 0) << "no point just below the series switch";
    EXPECT_GT(switchAbove, 0) << "no point just above the series switch";
    EXPECT_LE(series.err, kSeriesTolerance) << series.where;
    EXPECT_LE(logD.err, kLogTolerance) << logD.where;
  }
}

std::string stiffName(const ::testing::TestParamInfo<std::tuple<GlBackend, Variant>>& info) {
  std::string name = fmt::format("{}_{}", render::glBackendName(std::get<0>(info.param)),
                                 mdf::variantName(std::get<1>(info.param)));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllVariants, GlslStiff,
                         ::testing::Combine(::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                                            ::testing::ValuesIn(mdf::kAllVariants)),
                         stiffName);

}  // namespace
