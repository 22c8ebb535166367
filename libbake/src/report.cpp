// The report stage (bake/report.h): computeReport measures (the reference through
// report/reference_cache.h, the rows through report/rows.h, the stability sweeps through
// report/stability_section.h); the writers, one a file, are in report/; runReport does both.
#include "bake/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <tuple>

#include "bake/reference.h"
#include "files/atomic_file.h"
#include "gl/gl_context.h"
#include "gl/preview_renderer.h"
#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"
#include "report/common.h"
#include "report/verdict.h"
#include "stage_util.h"

#ifdef MDF_HAVE_EMBREE
#include "reference/reference.h"
#include "report/reference_cache.h"
#include "report/rows.h"
#include "report/scene_reference.h"
#include "report/stability_section.h"
#endif

namespace bake {

using render::FloatImage;
using render::Technique;

ImageError compareToReference(const FloatImage& image, const FloatImage& reference,
                              float exposure) {
  if (image.width != reference.width || image.height != reference.height || image.channels < 3 ||
      reference.channels < 3)
    throw std::invalid_argument("compareToReference: images of different sizes");
  const size_t n = size_t(image.width) * image.height;
  double maxLum = 0, maxR = 0;
  for (size_t k = 0; k < n; ++k) {
    maxLum = std::max(maxLum, luminance(&reference.pixels[k * reference.channels]));
    for (int c = 0; c < 3; ++c)
      maxR = std::max(maxR, double(reference.pixels[k * reference.channels + c]));
  }
  const FloatImage ti = render::toneMapToSrgb(image, exposure),
                   tr = render::toneMapToSrgb(reference, exposure);
  double se = 0, sr = 0, hse = 0, hsr = 0, maxE = 0, tse = 0;
  for (size_t k = 0; k < n; ++k) {
    const float* a = &image.pixels[k * image.channels];
    const float* r = &reference.pixels[k * reference.channels];
    const bool highlight = luminance(r) > 0.1 * maxLum;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a[c]) - r[c];
      se += d * d;
      sr += double(r[c]) * r[c];
      if (highlight) {
        hse += d * d;
        hsr += double(r[c]) * r[c];
      }
      maxE = std::max(maxE, std::abs(d));
      const double t = double(ti.pixels[k * 3 + c]) - tr.pixels[k * 3 + c];
      tse += t * t;
    }
  }
  ImageError e;
  e.relRmse = sr > 0 ? std::sqrt(se / sr) : NAN;
  e.maxError = maxR > 0 ? maxE / maxR : NAN;
  e.highlightRelRmse = hsr > 0 ? std::sqrt(hse / hsr) : NAN;
  const double mse = tse / double(3 * n);
  e.psnrDb = mse > 0 ? 10 * std::log10(1 / mse) : INFINITY;
  return e;
}

ReferenceParams reportReference(const ReportParams& p) {
  ReferenceParams r;
  r.size = p.size;
  r.spp = p.spp;
  r.cells = p.cells;
  r.seed = p.seed;
  r.noShadows = false;
  return r;
}

ReportFiles reportFiles(const fs::path& dir) {
  return {dir / "report.md", dir / "report.csv", dir / "report.json",       dir / "report.html",
          dir / "plot.png",  dir / "plot.svg",   dir / "contact_sheet.png", dir / "stability.md"};
}

fs::path reportRowImage(const fs::path& dir, const std::string& rowId) {
  return dir / "images" / (rowId + ".exr");
}

std::vector<fs::path> timedOutputsOf(const ReportRequest& rq) {
  const ReportFiles f = reportFiles(rq.dir);
  return {f.markdown, f.csv, f.json, f.html, f.plotPng, f.plotSvg};
}

std::vector<fs::path> outputsOf(const ReportRequest& rq) {
  const ReportFiles f = reportFiles(rq.dir);
  std::vector<fs::path> out = timedOutputsOf(rq);
  out.push_back(f.contactSheet);
  if (!rq.params.noStability) out.push_back(f.stability);
  for (const std::string& id : rowIds(rq)) out.push_back(reportRowImage(rq.dir, id));
#ifdef MDF_HAVE_EMBREE
  for (const fs::path& p : tracedReferencesOf(rq)) out.push_back(p);
#endif
  return out;
}

void validate(const ReportRequest& rq) {
  const ReportParams& p = rq.params;
  if (p.size * p.supersample > 8192)
    throw InputError(fmt::format("supersample {}: size x supersample at most 8192", p.supersample));
  if (rq.dir.empty()) throw InputError("-o: give the report's directory");
  if (!render::parseGlBackend(p.gl)) throw InputError("gl " + p.gl + ": one of osmesa, egl, auto");
  const Scene& s = rq.scene;
  checkTraceable(s);
  const std::vector<Technique> techniques = reportTechniques(p);
  const auto lutVariant = mdf::parseVariant(s.lut.variant);
  if (std::count(techniques.begin(), techniques.end(), Technique::LutWarp) &&
      (!lutVariant ||
       (*lutVariant != mdf::Variant::Mdf && *lutVariant != mdf::Variant::MdfJacobian)))
    throw InputError("lut-warp shades mdf or mdf-jacobian: set lut.variant to one of them");
  if (!rq.referenceExr.empty() && rq.referenceExr.extension() != ".exr")
    throw InputError("reference " + rq.referenceExr.string() + ": an .exr");
  // Each resolution's tables as baked (scene::ResolvedLut::bytes) and their GL textures,
  // one resolution at a time; a table file of the scene is not baked.
  for (const mdf::LutLayout& l : lutLayoutsOf(rq)) {
    double bytes = 0;
    for (const auto& [t, content, file] : {std::tuple{Technique::LutMdf, "mdf", s.lutMdfFile},
                                           std::tuple{Technique::LutWarp, "warp", s.lutWarpFile}}) {
      if (!file.empty() || std::count(techniques.begin(), techniques.end(), t) == 0) continue;
      scene::LutParams lp = s.lut;
      lp.content = content;
      lp.deltaRes = l.deltaRes;
      lp.hRes = l.hRes;
      try {
        bytes += 2 * scene::resolveLut(lp).bytes;
      } catch (const scene::ParamError& e) {
        throw InputError(fmt::format("lut_resolutions {}x{}: {}", l.deltaRes, l.hRes, e.what()));
      }
    }
    checkMemory(fmt::format("lut_resolutions {}x{}", l.deltaRes, l.hRes), bytes);
  }
  checkOutputPath("-o", rq.dir / "report.md");
}

#ifndef MDF_HAVE_EMBREE
ReportData computeReport(const ReportRequest&, Progress&, render::OutputSet*) {
  throw std::runtime_error(
      "built without Embree: reconfigure with -DMDF_WITH_EMBREE=ON (Debian package "
      "libembree-dev)");
}
#else

namespace {

// The report's data before any reference or row: the scene, the parameters, the directory.
ReportData reportData(const ReportRequest& rq, const TracedScene& traced) {
  ReportData d;
  d.sceneName = sceneLabel(rq.scene);
  d.sceneTitle = rq.scene.title;
  d.params = rq.params;
  d.dir = rq.dir;
  d.exposure = float(rq.scene.exposure);
  d.cells = referenceCells(traced.scene);
  if (!rq.scene.environmentFile.empty()) d.read.push_back(rq.scene.environmentFile);
  return d;
}

// sqrt(Σ var) / sqrt(Σ R²): the reference's own rel. RMSE.
double referenceNoise(const ReferenceFiles& ref) {
  double sv = 0, sr = 0;
  for (size_t k = 0; k < ref.radiance.pixels.size(); ++k) {
    sv += ref.variance.pixels[k];
    sr += double(ref.radiance.pixels[k]) * ref.radiance.pixels[k];
  }
  return sr > 0 ? std::sqrt(sv / sr) : 0;
}

// The reference at spp/16 and spp/4 (other seeds, independent of the full one) against
// the full one, then the full one's own row.
std::vector<ConvergenceRow> convergence(ReferenceCache& cache, const ReferenceFiles& ref,
                                        const ReportParams& p, float exposure) {
  std::vector<ConvergenceRow> rows;
  for (const auto& [spp, seed] : convergenceReferences(p)) {
    ReferenceFiles f = cache.obtain(spp, seed);
    ConvergenceRow c;
    c.spp = spp;
    c.seconds = f.seconds;
    c.cached = f.cached;
    c.relRmse = compareToReference(f.radiance, ref.radiance, exposure).relRmse;
    rows.push_back(c);
  }
  rows.push_back({p.spp, ref.seconds, 0, ref.cached});
  return rows;
}

std::unique_ptr<render::GlContext> reportGlContext(const ReportParams& p) {
  try {
    return render::createGlContext(*render::parseGlBackend(p.gl));
  } catch (const render::GlContextError& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace

ReportData computeReport(const ReportRequest& rq, Progress& progress,
                         render::OutputSet* references) {
  validate(rq);
  const Scene& scene = rq.scene;
  const ReportParams& p = rq.params;
  // The filtered rows read the surface's sub-texel moments (MATH.md 16).
  const SceneAssets assets =
      loadSceneAssets(scene, {true, true, p.filter != "none"}, rq.surface.get());
  const TracedScene traced = referenceScene(scene, assets, {p.cells});
  checkMemory(fmt::format("the reference's grid ({} cells a tile)", referenceCells(traced.scene)),
              referenceVertices(traced.scene) * 40.0 +
                  double(p.size) * p.size * p.supersample * p.supersample * 16 * 4);
  std::error_code ec;
  fs::create_directories(rq.dir / "images", ec);
  if (ec)
    throw InputError(
        fmt::format("-o {}: cannot create the directory: {}", rq.dir.string(), ec.message()));
  ReportData d = reportData(rq, traced);

  // The reference: given, cached by its key, or traced.
  render::OutputSet ownReferences;
  ReferenceCache cache(scene, traced, p, rq.dir, references ? *references : ownReferences,
                       progress);
  std::optional<ReferenceFiles> given;
  if (!rq.referenceExr.empty()) given = readGivenReference(rq, progress);
  if (given) {
    d.referenceReused = true;
    d.read.push_back(given->path);
    d.read.push_back(given->variancePath);
  }
  ReferenceFiles ref = given ? std::move(*given) : cache.obtain(p.spp, p.seed);
  d.referenceCached = ref.cached && !d.referenceReused;
  d.reference = ref.path;
  d.referenceVariance = ref.variancePath;
  d.referenceSeconds = ref.seconds;
  d.referenceNoise = referenceNoise(ref);
  // The shading-only reference, with the main one's spp and seed (so that its noise is
  // alike), and how far the real geometry moves the image from it.
  std::optional<ReferenceFiles> shadingRef;
  if (traced.pits) {
    shadingRef = cache.obtain(p.spp, p.seed, true);
    d.referenceShadingOnly = shadingRef->path;
    d.geometryRelRmse = compareToReference(shadingRef->radiance, ref.radiance, d.exposure).relRmse;
  }

  const std::unique_ptr<render::GlContext> context = reportGlContext(p);
  d.gl = context->description();
  progress.step("drawing");
  drawReportRows(rq, assets, *context, {ref.radiance, shadingRef ? &shadingRef->radiance : nullptr},
                 d, progress);
  if (!p.noConvergence) d.convergence = convergence(cache, ref, p, d.exposure);
  if (!p.noStability) {
    progress.step("stability");
    addStabilitySection(d, *context);
  }
  d.wrote = cache.wrote();
  d.referenceRadiance = std::move(ref.radiance);
  d.referenceVarianceImage = std::move(ref.variance);
  if (shadingRef) {
    d.referenceShadingOnlyRadiance = std::move(shadingRef->radiance);
    d.referenceShadingOnlyVarianceImage = std::move(shadingRef->variance);
  }
  if (!references) commitOutputs(ownReferences);
  return d;
}

#endif  // MDF_HAVE_EMBREE

void writeReportImages(const ReportData& d, render::OutputSet& set) {
  for (const ReportRow& r : d.rows) render::writeImage(set, r.image, r.pixels);
}

StageResult runReport(const ReportRequest& rq, Progress& progress) {
  render::OutputSet set;  // the references traced, then the report's files
  const ReportData d = computeReport(rq, progress, &set);
  progress.step("writing");
  const ReportFiles f = reportFiles(rq.dir);
  writeReportImages(d, set);
  writeReportCsv(d, set, f.csv);
  writeReportJson(d, set, f.json);
  const std::string warning = writeReportPlot(d, set, f.plotPng, f.plotSvg);
  if (!warning.empty()) progress.note(warning);
  writeReportContactSheet(d, set, f.contactSheet);
  writeReportStability(d, set, f.stability);
  writeReportHtml(d, set, f.html);
  writeReportMarkdown(d, set, f.markdown);
  commitOutputs(set);  // an interrupt here is the stage's Interrupted; the old set stays whole
  StageResult result;
  result.wrote = d.wrote;
  for (const fs::path& o : outputsOf(rq))
    if (std::find(result.wrote.begin(), result.wrote.end(), o) == result.wrote.end())
      result.wrote.push_back(o);
  result.read = d.read;
  const Verdict& v = reportVerdict(d);
  nlohmann::json& s = result.summary;
  s["scene"] = d.sceneName;
  s["referenceCached"] = d.referenceCached;
  s["referenceReused"] = d.referenceReused;
  s["reference"] = d.reference.string();
  s["referenceSeconds"] = d.referenceSeconds;
  s["markdown"] = (rq.dir / "report.md").string();
  s["csv"] = (rq.dir / "report.csv").string();
  s["json"] = (rq.dir / "report.json").string();
  s["html"] = (rq.dir / "report.html").string();
  s["plot"] = (rq.dir / "plot.png").string();
  s["plotSvg"] = (rq.dir / "plot.svg").string();
  s["contactSheet"] = (rq.dir / "contact_sheet.png").string();
  s["stability"] = d.stability.is_null() ? "" : (rq.dir / "stability.md").string();
  s["rows"] = d.rows.size();
  s["gl"] = d.gl;
  s["verdict"] = {{"rankedBy", v.rankedBy},
                  {"geometryDominates", v.geometryDominates},
                  {"timer", v.timer},
                  {"sentences",
                   {{"ranking", v.rankingSentence},
                    {"front", v.frontSentence},
                    {"budgets", v.budgetSentences},
                    {"timer", v.timerSentence}}}};
  return result;
}

}  // namespace bake
