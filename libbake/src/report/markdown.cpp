// report.md and stability.md (writeReportMarkdown, writeReportStability; bake/report.h).
#include <fmt/format.h>

#include <cmath>

#include "report/common.h"

namespace bake {

namespace {

// The verdict as markdown bullets (report.md's top): in plain words, then the detail.
std::string verdictMarkdown(const Verdict& v) {
  std::string md = "## Verdict\n\n";
  for (const std::string& s : v.plainSentences) md += "- " + s + "\n";
  md += "\n### How the verdict was reached\n\n";
  md += "- " + v.rankingSentence + "\n";
  md += "- " + v.frontSentence + "\n";
  for (const std::string& b : v.budgetSentences) md += "- " + b + "\n";
  md += "- " + v.timerSentence + "\n\n";
  return md;
}

std::string stabilityLine(const ReportData& d) {
  if (d.stability.is_null()) return "";
  return fmt::format(
      "**Stability** (MATH.md section 8): {} cases, {} NaN/Inf, worst error against double "
      "off the rim {:.3g} ({}); the sweeps are in [stability.md](stability.md).\n\n",
      d.stabilityCases, d.stabilityNonFinite, d.stabilityWorst, d.stabilityWorstAt);
}

// The rows against the reference, and what the measures mean.
std::string errorTable(const ReportData& d, const Verdict& v) {
  std::string md =
      "## Error against the reference\n\n"
      "| row | technique | LUT | filter | spp | frame ms | vs nmap | bake ms | rel. RMSE | max "
      "error | "
      "highlight rel. RMSE | PSNR dB | rel. RMSE, shading only | Pareto | rank |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    md += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.2f} | {:.4f} | {} "
        "| {} "
        "|\n",
        r.id, r.technique, r.lut, r.filter, r.samples, fmtMs(r.frameSeconds),
        fmtRatio(v.vsBaseline[k]),
        r.bakeSeconds > 0 ? fmt::format("{:.1f}", 1e3 * r.bakeSeconds) : "", r.relRmse, r.maxError,
        r.highlightRelRmse, r.psnrDb, r.shadingRelRmse, v.pareto[k] ? "yes" : "", v.rank[k]);
  }
  md += fmt::format(
      "\nrel. RMSE = sqrt(Σ(I−R)²)/sqrt(Σ R²) over pixels and channels; max error = max|I−R| / "
      "max R; highlight: pixels whose reference luminance exceeds 10% of its peak; PSNR of the "
      "tone-mapped images (Reinhard, sRGB, the scene's exposure). `ssN` rows: N×N samples a "
      "pixel, box-filtered. Pareto and rank: by {} (the verdict). The images are in "
      "`images/`.\n\n",
      v.rankedBy);
  return md;
}

// The cost table of Kang 2010, figure 14: the 1-spp rows.
std::string costTable(const ReportData& d, const Verdict& v) {
  const double gouraud = gouraudSeconds(d);
  std::string md =
      "## Cost (Kang 2010, figure 14), 1 sample per pixel\n\n| technique | ms/frame | cost vs "
      "Gouraud | cost vs nmap | FPS |\n|---|---|---|---|---|\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    if (r.samples == 1)
      md += fmt::format("| {}{}{} | {} | {:.3f} | {} | {:.1f} |\n", r.technique,
                        r.lut.empty() ? "" : " " + r.lut,
                        r.filter == "none" ? std::string() : fmt::format(" ({})", r.filter),
                        fmtMs(r.frameSeconds), gouraud > 0 ? r.frameSeconds / gouraud : NAN,
                        fmtRatio(v.vsBaseline[k]), 1 / r.frameSeconds);
  }
  return md;
}

}  // namespace

void writeReportMarkdown(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const ReportParams& p = d.params;
  const Verdict& v = reportVerdict(d);
  const std::string how = d.referenceReused ? "reused"
                          : d.referenceCached
                              ? "cached"
                              : fmt::format("traced in {:.2f} s", d.referenceSeconds);
  std::string md = fmt::format("# mdfbake report: {}\n\n{}\n\n", d.sceneName, d.sceneTitle);
  md += verdictMarkdown(v);
  md += stabilityLine(d);
  md += fmt::format(
      "- image {}x{}; reference {} spp, seed {}, {} grid cells a tile, `{}` ({})\n"
      "- preview: {}; frame times: the median over {} rounds of {} frames each (the techniques "
      "interleaved within a round) by {}, at the size drawn (supersampled rows draw {}x{})\n"
      "- reference noise (its own rel. RMSE, sqrt(Σ var)/sqrt(Σ R²)): {:.4g}\n\n",
      p.size, p.size, p.spp, p.seed, d.cells, inDir(d, d.reference), how, d.gl,
      timingRounds(p.frames).rounds, timingRounds(p.frames).perRound,
      d.gpuTimer ? "GL timer queries (GL_TIME_ELAPSED)" : "the CPU clock around glFinish",
      p.size * p.supersample, p.size * p.supersample, d.referenceNoise);
  md += errorTable(d, v);
  if (!d.referenceShadingOnly.empty())
    md += fmt::format(
        "**Shading only**: rel. RMSE against `{}`, the same scene traced on its smooth shape "
        "(the flat plane, sphere or torus: no pits carved, no shadow rays) and shaded with the "
        "pits' analytic normals, i.e. what an "
        "exact, unfiltered normal map gives: the error of the shading model and its filtering "
        "alone. The real geometry moves the reference {:.4f} (rel. RMSE) from it: parallax (a pit "
        "wall seen at an angle covers other pixels than its footprint, the near wall hides), "
        "masking and shadows, which no per-pixel normal-map technique models.\n\n",
        d.referenceShadingOnly.filename().string(), d.geometryRelRmse);
  if (!d.fittedModel.empty())
    md += fmt::format(
        "**gltf-fitted**: gltf-aniso with the maps of `[export] fit = \"engine\"` (MATH.md "
        "sections 17 and 17.6: level 0 made for the box mips an engine makes of it, drawn "
        "with them), {}; estimated error (the mean relative L2 distance in slope space) of "
        "the extension's fit {:.4f}, of the isotropic one {:.4f}. The gltf-aniso row keeps the "
        "material's lobe.\n\n",
        d.fittedModel == "isotropic"
            ? "isotropic GGX about the normal map, KHR_materials_anisotropy left out"
            : "KHR_materials_anisotropy in the geometric frame",
        d.fitExtensionError, d.fitIsotropicError);
  md += costTable(d, v);
  if (!d.convergence.empty()) {
    md +=
        "\n## The reference's convergence\n\nAgainst the final reference (whose own noise, "
        "above, is a floor). Lower counts use other seeds.\n\n| spp | seconds | rel. RMSE "
        "|\n|---|---|---|\n";
    for (const ConvergenceRow& c : d.convergence)
      md += fmt::format("| {} | {} | {} |\n", c.spp,
                        c.cached ? std::string("(cached)") : fmt::format("{:.2f}", c.seconds),
                        c.spp == p.spp ? "—" : fmt::format("{:.4f}", c.relRmse));
  }
  md += fmt::format(
      "\n## Files\n\n`report.html` (this report on one page, images inlined), `report.csv`, "
      "`report.json`, `plot.svg` and `plot.png` ({} against frame time, log axes, Pareto front "
      "in red), `contact_sheet.png` (each row and its error heat map, with the colour bar), "
      "{}`images/`, the reference EXRs.\n",
      v.geometryDominates ? "shading-only rel. RMSE" : "rel. RMSE",
      d.stability.is_null() ? "" : "`stability.md` (the stability sweeps), ");
  set.addText(path, md);
}

void writeReportStability(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  if (!d.stability.is_null()) set.addText(path, d.stabilityMarkdown);
}

}  // namespace bake
