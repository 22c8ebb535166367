// The GLSL stability sweep (glsl_sweep.h).
#include "report/glsl_sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gl/glsl_points.h"
#include "mdf/variants.h"
#include "report/stability.h"

namespace bake {

namespace {

// The peak of the floor for each of the first d.size() cases: the largest finite d over
// its (lobe, Δ) group, as in the CPU sweep.
std::vector<double> groupPeaks(const std::vector<SweepCase>& cases, const std::vector<double>& d) {
  const size_t n = d.size();
  std::vector<double> peak(n, 0.0);
  for (size_t k = 0; k < n;) {
    size_t e = k;
    double p = 0;
    while (e < n && cases[e].group == cases[k].group)
      p = std::max(p, std::isfinite(d[e]) ? d[e] : 0), ++e;
    std::fill(peak.begin() + long(k), peak.begin() + long(e), p);
    k = e;
  }
  return peak;
}

}  // namespace

GlslStabilityReport runGlslStabilitySweep(render::GlContext& context) {
  const render::GlApi& gl = context.gl();
  GlslStabilityReport out;
  out.gl = context.description();
  const std::vector<SweepCase> cases = stabilitySweepCases();
  // Every lobe has the same points in the same order (stability.h): the first lobe's
  // cases are the points, and case k of lobe j is cases[j * perLobe + k].
  size_t perLobe = 0;
  while (perLobe < cases.size() && cases[perLobe].ex == cases[0].ex &&
         cases[perLobe].ey == cases[0].ey)
    ++perLobe;
  if (perLobe == 0 || cases.size() % perLobe != 0)
    throw std::logic_error("GLSL sweep: the sweep's lobes do not share one point set");
  const size_t lobes = cases.size() / perLobe;
  std::vector<mdf::Vec3<float>> hf(perLobe), nf(perLobe);
  for (size_t k = 0; k < perLobe; ++k) {
    const SweepCase& c = cases[k];
    hf[k] = mdf::Vec3<float>(c.qx, c.qy, float(mdf::diskZ(mdf::Vec2<double>(c.qx, c.qy))));
    nf[k] = mdf::Vec3<float>(c.dx, c.dy, c.nz);
  }
  render::GlslPointEvaluator points(gl, hf, nf);
  for (mdf::Variant v : mdf::kAllVariants) {
    GlslVariantStability s;
    s.variant = std::string(mdf::variantName(v));
    for (size_t j = 0; j < lobes; ++j) {
      const SweepCase& first = cases[j * perLobe];
      const std::vector<float> rgba = points.evaluate(v, first.ex, first.ey);
      const mdf::Lobe<double> ld(first.ex, first.ey);
      const mdf::Lobe<float> lf(first.ex, first.ey);
      std::vector<double> d(perLobe);
      for (size_t k = 0; k < perLobe; ++k)
        d[k] = mdf::deformedMdf(v, ld, mdf::Tilt<double>::fromNormal(mdf::Vec3<double>(nf[k])),
                                mdf::Vec3<double>(hf[k]));
      const std::vector<double> peak = groupPeaks(cases, d);
      for (size_t k = 0; k < perLobe; ++k) {
        ++s.cases;
        const SweepCase& c = cases[j * perLobe + k];
        const float g = rgba[k * 4];
        if (!std::isfinite(g)) {
          ++s.nonFinite;
          continue;
        }
        if (g < 0) ++s.negative;
        if (!std::isfinite(d[k]) || !(peak[k] > 0)) continue;
        const double rel = flooredRelativeError(g, d[k], peak[k]);
        const double qz2 = 1 - (double(c.qx) * c.qx + double(c.qy) * c.qy);
        // The case's text only for a new worst (formatting it for every case was most of
        // the loop's time).
        auto where = [&] {
          return describeSweepCase(c) + fmt::format(" D={:.3g} peak={:.3g}", d[k], peak[k]);
        };
        if (qz2 < kRimZ * kRimZ) {
          if (rel > s.worstVsDoubleRim) s.worstVsDoubleRim = rel, s.worstCaseRim = where();
          continue;
        }
        if (rel > s.worstVsDouble) s.worstVsDouble = rel, s.worstCase = where();
        const float f = mdf::deformedMdf(v, lf, mdf::Tilt<float>::fromNormal(nf[k]), hf[k]);
        if (std::isfinite(f))
          s.worstCpuFloatVsDouble =
              std::max(s.worstCpuFloatVsDouble, flooredRelativeError(f, d[k], peak[k]));
      }
    }
    out.variants.push_back(s);
  }
  out.description = fmt::format(
      "The same {} cases per variant through shaders/mdf.glsl's deformedMdf (the function "
      "preview.frag shades with) in a fragment shader, one texel a point, on {}: h the unit "
      "vector over q, ñ = (Δ, ñ.z), the tilt tiltFromNormal(ñ) (libmdf: Tilt::fromNormal), "
      "against libmdf double on the same float inputs with the floored measure above; libmdf "
      "float on these inputs for comparison.",
      perLobe * lobes, out.gl);
  return out;
}

}  // namespace bake
