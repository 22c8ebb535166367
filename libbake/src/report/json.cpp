// report.json (writeReportJson, bake/report.h), through nlohmann-json.
#include <cmath>

#include "report/common.h"

namespace bake {

void writeReportJson(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  using Json = nlohmann::ordered_json;
  const double gouraud = gouraudSeconds(d);
  const Verdict& v = reportVerdict(d);
  auto finite = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  Json j;
  j["command"] = "report";
  j["scene"] = d.sceneName;
  j["size"] = d.params.size;
  j["spp"] = d.params.spp;
  j["seed"] = d.params.seed;
  j["gl"] = d.gl;
  Json verdict;
  verdict["rankedBy"] = v.rankedBy;
  verdict["geometryDominates"] = v.geometryDominates;
  verdict["geometryRelRmse"] =
      d.referenceShadingOnly.empty() ? Json(nullptr) : Json(d.geometryRelRmse);
  verdict["shadingSpread"] = v.shadingSpread;
  verdict["timer"] = v.timer;
  verdict["baseline"] = v.baseline >= 0 ? Json(d.rows[size_t(v.baseline)].id) : Json(nullptr);
  verdict["front"] = Json::array();
  for (size_t k : v.front) verdict["front"].push_back(d.rows[k].id);
  verdict["budgets"] = Json::array();
  for (const BudgetChoice& b : v.budgets)
    verdict["budgets"].push_back(
        {{"budget", b.budget},
         {"limitMs", finite(1e3 * b.limitSeconds)},
         {"best", b.row >= 0 ? Json(d.rows[size_t(b.row)].id) : Json(nullptr)}});
  verdict["flat"] = Json::array();
  for (size_t k = 0; k < d.rows.size(); ++k)
    if (v.flat[k]) verdict["flat"].push_back(d.rows[k].id);
  // The ranked error's noise (MATH.md section 15): the reference's own, each row's σ.
  verdict["noise"] = {{"referenceRelRmse", v.noise.ownRelRmse},
                      {"flatRelRmse", v.noise.flatRelRmse},
                      {"sigma", Json::object()}};
  for (size_t k = 0; k < v.noise.rowSigma.size() && k < d.rows.size(); ++k)
    verdict["noise"]["sigma"][d.rows[k].id] = v.noise.rowSigma[k];
  verdict["withinNoise"] = Json::array();
  for (const auto& [a, b] : v.withinNoise)
    verdict["withinNoise"].push_back({d.rows[a].id, d.rows[b].id});
  verdict["sentences"] = {{"plain", v.plainSentences},
                          {"ranking", v.rankingSentence},
                          {"front", v.frontSentence},
                          {"budgets", v.budgetSentences},
                          {"timer", v.timerSentence}};
  j["verdict"] = verdict;
  j["reference"] = {{"file", inDir(d, d.reference)},
                    {"variance", inDir(d, d.referenceVariance)},
                    {"cached", d.referenceCached},
                    {"reused", d.referenceReused},
                    {"seconds", d.referenceSeconds},
                    {"noiseRelRmse", d.referenceNoise},
                    {"cells", d.cells},
                    {"shadingOnlyFile", d.referenceShadingOnly.empty()
                                            ? Json(nullptr)
                                            : Json(d.referenceShadingOnly.filename().string())},
                    {"geometryRelRmse",
                     d.referenceShadingOnly.empty() ? Json(nullptr) : Json(d.geometryRelRmse)}};
  if (!d.fittedModel.empty())
    j["fitted"] = {{"model", d.fittedModel},
                   {"extensionError", d.fitExtensionError},
                   {"isotropicError", d.fitIsotropicError}};
  j["rows"] = Json::array();
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    j["rows"].push_back({{"id", r.id},
                         {"technique", r.technique},
                         {"lut", r.lut},
                         {"filter", r.filter},
                         {"samples", r.samples},
                         {"frameMs", 1e3 * r.frameSeconds},
                         {"bakeMs", 1e3 * r.bakeSeconds},
                         {"relRmse", r.relRmse},
                         {"maxError", r.maxError},
                         {"highlightRelRmse", r.highlightRelRmse},
                         {"psnrDb", r.psnrDb},
                         {"shadingRelRmse", r.shadingRelRmse},
                         {"costVsGouraud", gouraud > 0 ? r.frameSeconds / gouraud : NAN},
                         {"costVsNmap", finite(v.vsBaseline[k])},
                         {"pareto", bool(v.pareto[k])},
                         {"rank", v.rank[k]}});
  }
  j["convergence"] = Json::array();
  for (const ConvergenceRow& c : d.convergence)
    j["convergence"].push_back(
        {{"spp", c.spp}, {"seconds", c.seconds}, {"relRmse", c.relRmse}, {"cached", c.cached}});
  if (!d.stability.is_null()) {
    j["stabilitySummary"] = {{"cases", d.stabilityCases},
                             {"nonFinite", d.stabilityNonFinite},
                             {"worst", d.stabilityWorst},
                             {"worstAt", d.stabilityWorstAt}};
    j["stability"] = d.stability;
  }
  set.addText(path, j.dump() + "\n");
}

}  // namespace bake
