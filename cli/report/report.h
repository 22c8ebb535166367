// mdfbake report as a function: the reference of a plane scene against the preview's
// techniques on the same camera (issue 5), callable from other subcommands (bake) with a
// ReportRequest instead of argv.
//
// What it writes into the output directory:
//   reference-<hash>.exr, reference-<hash>.variance.exr  the reference (cached: a file whose
//                      mdfbake:key attribute equals this run's key is read, not rendered);
//                      the convergence renders (spp/16, spp/4) are cached the same way
//   reference-shading-<hash>.exr (and .variance.exr)  the shading-only reference (below), cached
//                      the same way; scenes with pits only
//   images/<row>.exr   every technique's linear image (1 spp, and supersampled then
//                      box-filtered down to the same size)
//   report.md, report.csv, report.json  the tables; plot.png (error against frame time,
//                      log axes, Pareto front); contact_sheet.png (images and heat maps)
//
// Error measures, over all pixels and the three channels, I the image, R the reference:
//   rel_rmse       sqrt(Σ (I - R)²) / sqrt(Σ R²)
//   max_error      max |I - R| / max R           (max R over all pixel-channels)
//   highlight_rel_rmse  rel_rmse over the pixels where the reference's luminance
//                  (Rec. 709) exceeds 10% of its maximum
//   psnr_db        10 log10(1 / MSE) of the two tone-mapped images (toneMapToSrgb with the
//                  scene's exposure, in [0, 1])
//   shading_rel_rmse  rel_rmse against the shading-only reference (ReportResult)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mdf/lut.h"
#include "render/preview_renderer.h"
#include "scene.h"

namespace cli {

struct ReportRequest {
  Scene scene;     // a plane scene (referenceBuiltinScene for the built-ins)
  int size = 256;  // output side, pixels
  int spp = 64;    // the reference's samples per pixel
  uint64_t seed = 1;
  int cellsPerTile = 0;  // the reference's tessellation (0: the rule)
  std::filesystem::path outputDir;
  // Per-pixel techniques and gouraud; lut-mdf / lut-warp here are shaded at each of
  // lutResolutions. Empty: all.
  std::vector<render::Technique> techniques;
  std::vector<mdf::LutLayout> lutResolutions;  // empty: the scene's lut.delta_res x h_res
  int supersample = 4;      // n: n×n samples per pixel for the supersampled rows (1: none)
  int frames = 20;          // frames timed per row (at least 1)
  bool convergence = true;  // the reference at spp/16 and spp/4 against the full one
  bool stability = true;    // the sweep of MATH.md section 8
  std::string gl = "auto";
  bool quiet = false;  // no progress bars or notes on stderr
};

struct ReportRow {
  std::string id;           // file stem in images/: "mdf_1spp", "lut-warp_16x64_ss4"
  std::string technique;    // "mdf", "lut-warp", ...
  std::string lut;          // "16x64" for the lut rows, else empty
  int samples = 1;          // per pixel: 1 or supersample²
  double frameSeconds = 0;  // per frame at the size actually drawn
  double bakeSeconds = 0;   // tabulating the LUT (lut rows), else 0
  double relRmse = 0, maxError = 0, highlightRelRmse = 0, psnrDb = 0;
  // rel_rmse against the shading-only reference (ReportResult): the error of the shading
  // model and its filtering alone. Equal to relRmse for a scene without pits.
  double shadingRelRmse = 0;
  std::filesystem::path image;
};

struct ConvergenceRow {
  int spp = 0;
  double seconds = 0;
  double relRmse = 0;  // against the full reference (whose own noise is in it)
  bool cached = false;
};

struct ReportResult {
  bool referenceCached = false;
  std::filesystem::path reference, referenceVariance, markdown, csv, json, plot, contactSheet;
  double referenceSeconds = 0;  // of the render (as recorded in the cached file when cached)
  double referenceNoise = 0;    // sqrt(Σ var) / sqrt(Σ R²): the reference's own rel. RMSE
  // For a scene with pits, the shading-only reference: the same scene traced on the flat
  // plane (no pits carved, no shadow rays) shaded with the pits' analytic normals, i.e.
  // what an exact, unfiltered normal map gives, and its rel. RMSE against the reference:
  // the share of the error that is the real geometry (parallax: a wall seen at an angle
  // covers other pixels than its footprint; masking; shadows), which no per-pixel
  // normal-map technique models. Empty / 0 without pits.
  std::filesystem::path referenceShadingOnly;
  double geometryRelRmse = 0;
  std::vector<ReportRow> rows;
  std::vector<ConvergenceRow> convergence;
  std::string gl;  // the GL context's description
};

// The error measures above for one image against the reference (same size, 3 channels
// or more; the first 3 are used).
struct ImageError {
  double relRmse = 0, maxError = 0, highlightRelRmse = 0, psnrDb = 0;
};
ImageError compareToReference(const render::FloatImage& image, const render::FloatImage& reference,
                              float exposure);

// Throws UsageError for a request or scene that cannot be reported (exit status 2),
// std::runtime_error for failures on the way (GL, files).
ReportResult runReport(const ReportRequest& request);

}  // namespace cli
