// The report stage: the reference of a plane, sphere or torus scene against the preview's
// techniques on the same camera. computeReport measures; the writers turn its data into the files
// below; runReport does both and puts them in place together (render::OutputSet).
//
// What it writes into the output directory:
//   reference-<hash>.exr, reference-<hash>.variance.exr  the reference (cached: a file whose
//                      mdfbake:key attribute equals this run's key is read, not rendered),
//                      unless the request gives one with the same key (ReportRequest);
//                      the convergence renders (spp/16, spp/4) are cached the same way
//   reference-shading-<hash>.exr (and .variance.exr)  the shading-only reference (below), cached
//                      the same way; scenes with pits only
//   images/<row>.exr   every technique's linear image (1 spp, and supersampled then
//                      box-filtered down to the same size)
//   report.md, report.csv, report.json  the verdict (report/verdict.h: Pareto front, the
//                      best row within each frame budget, the error ranked by) and the
//                      tables, each row with its pareto flag and rank
//   report.html        all of it on one self-contained page (images as data URIs)
//   plot.svg, plot.png  error against frame time, log axes, Pareto front
//   contact_sheet.png  images and heat maps, with the heat maps' colour bar and scale
//   stability.md       the float-stability sweeps (MATH.md section 8); not with no_stability
//
// Error measures, over all pixels and the three channels, I the image, R the reference:
//   rel_rmse       sqrt(Σ (I - R)²) / sqrt(Σ R²)
//   max_error      max |I - R| / max R           (max R over all pixel-channels)
//   highlight_rel_rmse  rel_rmse over the pixels where the reference's luminance
//                  (Rec. 709) exceeds 10% of its maximum
//   psnr_db        10 log10(1 / MSE) of the two tone-mapped images (toneMapToSrgb with the
//                  scene's exposure, in [0, 1])
//   shading_rel_rmse  rel_rmse against the shading-only reference (ReportData)
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake/reference.h"
#include "bake/stage.h"
#include "bake/surface.h"
#include "files/atomic_file.h"
#include "mdf/lut.h"
#include "oiio/image_io.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

struct ReportParams {
  int size = 256;  // output side, pixels
  int spp = 64;    // the reference's samples per pixel
  int cells = 0;   // the reference's grid cells across a tile (0: the rule of reference.h)
  uint64_t seed = 1;
  std::string techniques;      // comma list or "all"; empty: all (gouraud, nmap always timed)
  std::string lutResolutions;  // "MxN,..." for lut-mdf and lut-warp; empty: the scene's
  int supersample = 4;         // n: n×n samples per pixel for the supersampled rows (1: none)
  int frames = 20;             // frames timed per row
  std::string gl = "auto";
  std::string timer = "auto";       // auto, cpu, gl (reportTable)
  std::string budgets = "1,1.5,3";  // the verdict's frame budgets, multiples of nmap's
  std::string filter = "none";      // none, moments (the filtered forms), both (reportTable)
  bool noConvergence = false;       // skip the reference at spp/16 and spp/4
  bool noStability = false;         // skip the sweeps of MATH.md section 8
};

// The parameters of [report] (and of the flags of mdfbake report).
const scene::ParamTable<ReportParams>& reportTable();

// The reference the report compares with, as reference-stage parameters: size, spp, cells,
// seed, shadows on. A reference stage whose referenceTable().key() is this one's (same
// scene) writes the reference the report reuses.
ReferenceParams reportReference(const ReportParams& params);

// The LUT layouts of params.lutResolutions (checked by the table).
std::vector<mdf::LutLayout> reportLutLayouts(const ReportParams& params);
// The frame budgets of params.budgets (checked by the table).
std::vector<double> reportBudgets(const ReportParams& params);

struct ReportRequest {
  scene::Scene scene;  // a plane, sphere or torus scene (loadReferenceScene for the built-ins)
  ReportParams params;
  fs::path dir;  // created; the report's files and its reference cache
  // A reference from the reference stage (and its variance; empty: beside it with
  // .variance.exr), used instead of tracing when its mdfbake:key is the report's
  // (referenceKey of the scene with size, spp, cells, seed, shadows on). Else traced, and
  // a note says why.
  fs::path referenceExr, referenceVariance;
  // The bake's surface of [normal_map.pits] (bake/surface.h); null: made here.
  std::shared_ptr<SurfaceSource> surface;
};

struct ReportRow {
  std::string id;               // file stem in images/: "mdf_1spp", "lut-warp_16x64_ss4",
                                // "frame_moments_1spp"
  std::string technique;        // "mdf", "lut-warp", ...
  std::string lut;              // "16x64" for the lut rows, else empty
  std::string filter = "none";  // "moments": the technique's filtered form (MATH.md 16)
  int samples = 1;              // per pixel: 1 or supersample²
  double frameSeconds = 0;      // per frame at the size actually drawn
  double bakeSeconds = 0;       // tabulating the LUT (lut rows), else 0
  double relRmse = 0, maxError = 0, highlightRelRmse = 0, psnrDb = 0;
  // rel_rmse against the shading-only reference (ReportData): the error of the shading
  // model and its filtering alone. Equal to relRmse for a scene without pits.
  double shadingRelRmse = 0;
  fs::path image;             // dir / images / <id>.exr
  render::FloatImage pixels;  // the row's linear image at the output size
};

struct ConvergenceRow {
  int spp = 0;
  double seconds = 0;  // of the render; 0 when read from the cache
  double relRmse = 0;  // against the full reference (whose own noise is in it)
  bool cached = false;
};

struct Verdict;  // report/verdict.h

struct ReportData {
  // The verdict, made once from the final rows by the first writer that asks
  // (report/common.h reportVerdict): every writer states the same one.
  mutable std::shared_ptr<const Verdict> verdict;
  std::string sceneName, sceneTitle;
  ReportParams params;
  fs::path dir;
  float exposure = 1;
  int cells = 0;  // the reference's grid cells a tile
  // The reference: reused (given by the request), cached (read from dir) or traced.
  bool referenceCached = false, referenceReused = false;
  fs::path reference, referenceVariance;
  render::FloatImage referenceRadiance, referenceVarianceImage;
  double referenceSeconds = 0;  // of the trace; 0 when reused or cached
  double referenceNoise = 0;    // sqrt(Σ var) / sqrt(Σ R²): the reference's own rel. RMSE
  // For a scene with pits, the shading-only reference: the same scene traced on the smooth
  // shape (the flat plane, sphere or torus: no pits carved, no shadow rays) shaded with the
  // pits' analytic normals in its tangent frame (render::shadingOnlyScene), i.e.
  // what an exact, unfiltered normal map gives, and its rel. RMSE against the reference:
  // the share of the error that is the real geometry (parallax: a wall seen at an angle
  // covers other pixels than its footprint; masking; shadows), which no per-pixel
  // normal-map technique models. Empty / 0 without pits.
  fs::path referenceShadingOnly;
  render::FloatImage referenceShadingOnlyRadiance, referenceShadingOnlyVarianceImage;
  double geometryRelRmse = 0;
  std::vector<ReportRow> rows;
  // The gltf-fitted rows' maps (MATH.md section 17): the stock model the fit chose
  // ("extension" or "isotropic"; empty: no such row) and the mean estimated error of each.
  std::string fittedModel;
  double fitExtensionError = 0, fitIsotropicError = 0;
  std::vector<ConvergenceRow> convergence;
  std::string gl;         // the GL context's description
  bool gpuTimer = false;  // frames timed by GL timer queries (else by the CPU clock)
  // The stability sweeps as JSON (null when skipped) and as markdown (stability.md), and
  // their summary: cases, NaN/Inf results, the worst error against double off the rim
  // (floored, report/stability.h) and where.
  nlohmann::ordered_json stability;
  std::string stabilityMarkdown;
  uint64_t stabilityCases = 0, stabilityNonFinite = 0;
  double stabilityWorst = 0;
  std::string stabilityWorstAt;
  std::vector<fs::path> read, wrote;  // the reference files read; cache files written
};

// The error measures above for one image against the reference (same size, 3 channels
// or more; the first 3 are used).
struct ImageError {
  double relRmse = 0, maxError = 0, highlightRelRmse = 0, psnrDb = 0;
};
ImageError compareToReference(const render::FloatImage& image, const render::FloatImage& reference,
                              float exposure);

// The files of a report in its directory, as runReport writes them.
struct ReportFiles {
  fs::path markdown, csv, json, html, plotPng, plotSvg, contactSheet, stability;
};
ReportFiles reportFiles(const fs::path& dir);
// A row's image: images/<row>.exr in the report's directory.
fs::path reportRowImage(const fs::path& dir, const std::string& rowId);

// report.md, report.csv, report.json, report.html, plot.png, plot.svg, contact_sheet.png,
// images/<row>.exr, stability.md unless no_stability, and the reference cache files a
// report with an empty cache traces (named by their key; built without Embree, none).
std::vector<fs::path> outputsOf(const ReportRequest& request);
// The outputs that hold frame times (the verdict ranks by them): report.md, .csv, .json,
// .html and the plots; they differ from run to run, the others are byte-identical.
std::vector<fs::path> timedOutputsOf(const ReportRequest& request);

// The parameters, the scene (traceable: checkTraceable; lut-warp's variant), the directory.
// Throws InputError.
void validate(const ReportRequest& request);

// Traces (step "tracing") or reuses the reference, draws and times every row (step
// "drawing"), the convergence and the stability sweep. Writes only the reference cache
// in request.dir: the references it traces go into `references` when given (in place when
// that set commits), else into a set of its own committed at the end, so that an
// interrupted report adds nothing. Throws InputError, Interrupted, std::runtime_error.
ReportData computeReport(const ReportRequest& request, Progress& progress,
                         render::OutputSet* references = nullptr);

// The writers, one file each, as members of `set` (in place together at set.commit()).
// Each recomputes the verdict (report/verdict.h) from the data: Pareto flags and ranks
// by the error it ranks with.
void writeReportImages(const ReportData& data, render::OutputSet& set);  // at row.image
void writeReportMarkdown(const ReportData& data, render::OutputSet& set, const fs::path& path);
void writeReportCsv(const ReportData& data, render::OutputSet& set, const fs::path& path);
void writeReportJson(const ReportData& data, render::OutputSet& set, const fs::path& path);
// The stability sweeps (nothing when skipped).
void writeReportStability(const ReportData& data, render::OutputSet& set, const fs::path& path);
// One self-contained page: the verdict, the tables, the plot (SVG), the colour bar and
// the contact sheet inlined as data URIs; a script sets the title to "images-ok N" once
// every image has loaded.
void writeReportHtml(const ReportData& data, render::OutputSet& set, const fs::path& path);
// The plot (PNG and SVG) and the contact sheet return a warning (text not drawn: no font)
// or "".
std::string writeReportPlot(const ReportData& data, render::OutputSet& set, const fs::path& png,
                            const fs::path& svg);
std::string writeReportContactSheet(const ReportData& data, render::OutputSet& set,
                                    const fs::path& path);

// computeReport, then every writer into request.dir, one OutputSet with the references
// traced. summary: scene,
// referenceCached, referenceReused, reference, markdown, csv, json, html, plot, plotSvg,
// contactSheet, stability, rows, gl, verdict (rankedBy, geometryDominates, timer,
// sentences).
StageResult runReport(const ReportRequest& request, Progress& progress);

}  // namespace bake
