#include "report/stability_section.h"

#include <fmt/format.h>

#include <string>

#include "report/glsl_sweep.h"
#include "report/stability.h"

namespace bake {

namespace {

using Json = nlohmann::ordered_json;

// Text for a markdown table cell: '|' escaped (the cases name |Δ|).
std::string mdCell(const std::string& text) {
  std::string o;
  for (char c : text) {
    if (c == '|') o += '\\';
    o += c;
  }
  return o;
}

Json stabilityJson(const StabilityReport& stab, const GlslStabilityReport& glsl) {
  Json j;
  j["variants"] = Json::array();
  for (const VariantStability& v : stab.variants)
    j["variants"].push_back({{"variant", v.variant},
                             {"cases", v.cases},
                             {"nonFiniteFloat", v.nonFiniteFloat},
                             {"nonFiniteDouble", v.nonFiniteDouble},
                             {"worstFloatVsDouble", v.worstRelative},
                             {"worstCase", v.worstCase},
                             {"worstFloatVsDoubleRim", v.worstRelativeRim},
                             {"worstCaseRim", v.worstCaseRim},
                             {"worstUlps", v.worstUlps},
                             {"belowFloor", v.belowFloor},
                             {"floatUnderflow", v.floatUnderflow}});
  j["warps"] = Json::array();
  for (const WarpStability& w : stab.warps)
    j["warps"].push_back({{"warp", w.warp},
                          {"cases", w.cases},
                          {"nonFinite", w.nonFinite},
                          {"forwardOfInverseDouble", w.forwardOfInverseDouble},
                          {"inverseOfForwardDouble", w.inverseOfForwardDouble},
                          {"forwardOfInverseFloat", w.forwardOfInverseFloat},
                          {"inverseOfForwardFloat", w.inverseOfForwardFloat}});
  Json gv = Json::array();
  for (const GlslVariantStability& v : glsl.variants)
    gv.push_back({{"variant", v.variant},
                  {"cases", v.cases},
                  {"nonFinite", v.nonFinite},
                  {"negative", v.negative},
                  {"worstVsDouble", v.worstVsDouble},
                  {"worstCase", v.worstCase},
                  {"worstVsDoubleRim", v.worstVsDoubleRim},
                  {"worstCaseRim", v.worstCaseRim},
                  {"worstCpuFloatVsDouble", v.worstCpuFloatVsDouble}});
  j["glsl"] = {{"gl", glsl.gl}, {"variants", gv}};
  j["brdfCases"] = stab.brdfCases;
  j["brdfNonFinite"] = stab.brdfNonFinite;
  j["brdfBelowHorizonNonZero"] = stab.brdfBelowHorizonNonZero;
  return j;
}

// The CPU sweep's tables: the variants, the warps' round trips, the BRDF's horizon.
std::string cpuMarkdown(const std::string& sceneName, const StabilityReport& stab) {
  std::string md = fmt::format(
      "# mdfbake report: {}, stability\n\nThe float-stability sweeps of MATH.md section 8, "
      "from `mdfbake report` (report.md links here).\n"
      "\n## Stability (MATH.md section 8), CPU float and double\n\n{}\n\n",
      sceneName, stab.description);
  md +=
      "| variant | cases | NaN/Inf float | NaN/Inf double | worst float vs double (floored) "
      "| at | on the rim | at | worst ulps | under the floor | float underflows |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VariantStability& v : stab.variants)
    md += fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} | {} | {} |\n",
                      v.variant, v.cases, v.nonFiniteFloat, v.nonFiniteDouble, v.worstRelative,
                      mdCell(v.worstCase), v.worstRelativeRim, mdCell(v.worstCaseRim), v.worstUlps,
                      v.belowFloor, v.floatUnderflow);
  md +=
      "\n| warp | cases | NaN/Inf | T(T⁻¹(q)) double | T⁻¹(T(p)) double | T(T⁻¹(q)) float | "
      "T⁻¹(T(p)) float |\n|---|---|---|---|---|---|---|\n";
  for (const WarpStability& w : stab.warps)
    md += fmt::format("| {} | {} | {} | {:.3g} | {:.3g} | {:.3g} | {:.3g} |\n", w.warp, w.cases,
                      w.nonFinite, w.forwardOfInverseDouble, w.inverseOfForwardDouble,
                      w.forwardOfInverseFloat, w.inverseOfForwardFloat);
  md +=
      "\nRound trips over the sweep's disk points (inside the disk), tilts with c = 1 - |Δ|². "
      "Near the rim the warps contract by 1 - |Δ| (1e-7 at the stiffest tilt), so a round "
      "trip through that side is conditioned as eps / (1 - |Δ|): about 1e-9 in double, and "
      "of order 1 in float, which cannot hold 1 - |Δ| = 1e-7 to better than 6e-8.\n";
  md += fmt::format(
      "\nBRDF with l or v at or below the horizon: {} cases, {} NaN/Inf, {} non-zero below the "
      "horizon.\n",
      stab.brdfCases, stab.brdfNonFinite, stab.brdfBelowHorizonNonZero);
  return md;
}

std::string glslMarkdown(const GlslStabilityReport& glsl) {
  std::string md = fmt::format(
      "\n## Stability in GLSL, through the preview's shader code\n\n{}\n\n"
      "| variant | cases | NaN/Inf | D < 0 | worst GLSL vs double (floored) | at | on the rim | "
      "at | libmdf float vs double, same inputs |\n|---|---|---|---|---|---|---|---|---|\n",
      glsl.description);
  for (const GlslVariantStability& v : glsl.variants)
    md += fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} |\n", v.variant,
                      v.cases, v.nonFinite, v.negative, v.worstVsDouble, mdCell(v.worstCase),
                      v.worstVsDoubleRim, mdCell(v.worstCaseRim), v.worstCpuFloatVsDouble);
  return md;
}

// The summary line of report.md: every case, every NaN/Inf, the worst float or GLSL
// error against double off the rim (floored, stability.h).
void summarise(ReportData& d, const StabilityReport& stab, const GlslStabilityReport& glsl) {
  uint64_t cases = stab.brdfCases, nonFinite = stab.brdfNonFinite;
  double worst = 0;
  std::string worstAt;
  for (const VariantStability& v : stab.variants) {
    cases += v.cases;
    nonFinite += v.nonFiniteFloat + v.nonFiniteDouble;
    if (v.worstRelative > worst) worst = v.worstRelative, worstAt = v.variant + ", CPU float";
  }
  for (const WarpStability& w : stab.warps) cases += w.cases, nonFinite += w.nonFinite;
  for (const GlslVariantStability& v : glsl.variants) {
    cases += v.cases;
    nonFinite += v.nonFinite;
    if (v.worstVsDouble > worst) worst = v.worstVsDouble, worstAt = v.variant + ", GLSL";
  }
  d.stabilityCases = cases;
  d.stabilityNonFinite = nonFinite;
  d.stabilityWorst = worst;
  d.stabilityWorstAt = worstAt;
}

}  // namespace

void addStabilitySection(ReportData& d, render::GlContext& context) {
  const StabilityReport stab = runStabilitySweep();
  context.makeCurrent();
  const GlslStabilityReport glsl = runGlslStabilitySweep(context);
  d.stability = stabilityJson(stab, glsl);
  d.stabilityMarkdown = cpuMarkdown(d.sceneName, stab) + glslMarkdown(glsl);
  summarise(d, stab, glsl);
}

}  // namespace bake
