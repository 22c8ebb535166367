#include "report/common.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <system_error>

#include "stage_util.h"

namespace bake {

using render::Technique;

double luminance(const float* p) {
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

TimingRounds timingRounds(int frames) {
  const int rounds = std::clamp(frames / 2, 1, 64);
  return {rounds, std::max(1, frames / rounds)};
}

std::vector<Technique> reportTechniques(const ReportParams& p) {
  std::vector<Technique> out;
  const std::vector<std::string> names = techniqueList(p.techniques);
  if (names.empty() || (names.size() == 1 && names[0] == "all"))
    out.assign(render::kAllTechniques.begin(), render::kAllTechniques.end());
  else
    for (const std::string& n : names) {
      const auto t = render::parseTechnique(n);
      if (!t) throw InputError(fmt::format("techniques: unknown technique '{}'", n));
      if (std::find(out.begin(), out.end(), *t) == out.end()) out.push_back(*t);
    }
  // Gouraud always, as the baseline of the cost table; nmap, that of the verdict's budgets.
  if (std::find(out.begin(), out.end(), Technique::Nmap) == out.end())
    out.insert(out.begin(), Technique::Nmap);
  if (std::find(out.begin(), out.end(), Technique::Gouraud) == out.end())
    out.insert(out.begin(), Technique::Gouraud);
  return out;
}

std::vector<mdf::LutLayout> lutLayoutsOf(const ReportRequest& rq) {
  std::vector<mdf::LutLayout> l = reportLutLayouts(rq.params);
  if (l.empty()) l.push_back({int(rq.scene.lut.deltaRes), int(rq.scene.lut.hRes)});
  return l;
}

bool isLut(Technique t) {
  return t == Technique::LutMdf || t == Technique::LutWarp;
}

std::string rowId(const std::string& technique, const std::string& lut, int n, mdf::Filter filter) {
  return technique + (lut.empty() ? "" : "_" + lut) +
         (filter == mdf::Filter::None ? "" : "_" + std::string(mdf::filterName(filter))) +
         (n == 1 ? "_1spp" : fmt::format("_ss{}", n));
}

std::vector<std::pair<Technique, mdf::Filter>> reportShadings(const ReportParams& p) {
  std::vector<std::pair<Technique, mdf::Filter>> out;
  const std::vector<Technique> techniques = reportTechniques(p);
  // gouraud and nmap stay unfiltered: the cost table's and the verdict's baselines.
  for (Technique t : techniques)
    if (!isLut(t) && (p.filter != "moments" || t == Technique::Gouraud || t == Technique::Nmap))
      out.emplace_back(t, mdf::Filter::None);
  if (p.filter != "none")
    for (Technique t : techniques)
      if (render::techniqueHasFilteredForm(t)) out.emplace_back(t, mdf::Filter::Moments);
  return out;
}

bool hasFittedRow(const ReportRequest& rq) {
  const std::vector<Technique> t = reportTechniques(rq.params);
  return (rq.scene.pits || !rq.scene.normalMapFile.empty()) &&
         std::find(t.begin(), t.end(), Technique::GltfAniso) != t.end();
}

std::vector<std::string> rowIds(const ReportRequest& rq) {
  const std::vector<Technique> techniques = reportTechniques(rq.params);
  std::vector<int> samples = {1};
  if (rq.params.supersample > 1) samples.push_back(rq.params.supersample);
  std::vector<std::string> ids;
  for (int n : samples)
    for (const auto& [t, f] : reportShadings(rq.params))
      ids.push_back(rowId(std::string(render::techniqueName(t)), "", n, f));
  if (hasFittedRow(rq))
    for (int n : samples) ids.push_back(rowId(kFittedRow, "", n));
  for (const mdf::LutLayout& l : lutLayoutsOf(rq))
    for (Technique t : {Technique::LutMdf, Technique::LutWarp}) {
      if (std::find(techniques.begin(), techniques.end(), t) == techniques.end()) continue;
      for (int n : samples)
        ids.push_back(rowId(std::string(render::techniqueName(t)),
                            fmt::format("{}x{}", l.deltaRes, l.hRes), n));
    }
  return ids;
}

const Verdict& reportVerdict(const ReportData& d) {
  if (d.verdict) return *d.verdict;
  VerdictInput in;
  for (const ReportRow& r : d.rows)
    in.rows.push_back(
        {r.id, r.filter == "none" ? r.technique : fmt::format("{} ({})", r.technique, r.filter),
         r.samples, r.frameSeconds, r.relRmse, r.shadingRelRmse});
  in.hasShadingReference = !d.referenceShadingOnly.empty();
  in.geometryRelRmse = d.geometryRelRmse;
  in.budgets = reportBudgets(d.params);
  in.gpuTimer = d.gpuTimer;
  in.gl = d.gl;
  std::vector<const render::FloatImage*> images;
  for (const ReportRow& r : d.rows) images.push_back(&r.pixels);
  in.fullNoise = errorNoise(images, d.referenceRadiance, d.referenceVarianceImage);
  if (in.hasShadingReference)
    in.shadingNoise =
        errorNoise(images, d.referenceShadingOnlyRadiance, d.referenceShadingOnlyVarianceImage);
  d.verdict = std::make_shared<const Verdict>(computeVerdict(in));
  return *d.verdict;
}

double gouraudSeconds(const ReportData& d) {
  for (const ReportRow& r : d.rows)
    if (r.technique == "gouraud" && r.samples == 1) return r.frameSeconds;
  return 0.0;
}

std::string inDir(const ReportData& d, const fs::path& file) {
  std::error_code ec;
  const fs::path rel = fs::proximate(file, d.dir, ec);
  return (ec ? file.filename() : rel).generic_string();
}

std::string fmtMs(double seconds) {
  return fmt::format("{:.3f}", 1e3 * seconds);
}

std::string fmtRatio(double x) {
  return std::isfinite(x) ? fmt::format("{:.2f}", x) : std::string("");
}

}  // namespace bake
