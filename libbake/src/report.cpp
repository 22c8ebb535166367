// The report stage (bake/report.h): compute, then one writer a file.
#include "bake/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "bake/reference.h"
#include "preview_setup.h"
#include "render/atomic_file.h"
#include "render/canvas.h"
#include "render/contact_sheet.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/preview_renderer.h"
#include "report/plot.h"
#include "report/verdict.h"
#include "stage_util.h"

#ifdef MDF_HAVE_EMBREE
#include "render/reference.h"
#include "report/glsl_sweep.h"
#include "report/scene_reference.h"
#include "report/stability.h"
#endif

namespace bake {

namespace {

using render::FloatImage;
using render::Technique;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The preview's setup of a scene (the same function as `mdfbake preview`'s) at width².
render::PreviewSetup previewSetup(const Scene& s, const SceneAssets& assets, int width) {
  render::PreviewSetup p = makePreviewSetup(s, assets);
  p.width = p.height = width;
  return p;
}

// A row's timing: `rounds` rounds of `perRound` frames (the rule of the preview's cost
// table, preview.cpp), the median round kept.
struct TimingRounds {
  int rounds, perRound;
};
TimingRounds timingRounds(int frames) {
  const int rounds = std::clamp(frames / 2, 1, 64);
  return {rounds, std::max(1, frames / rounds)};
}

// The mean of each n×n block.
FloatImage boxDown(const FloatImage& in, int n) {
  if (n == 1) return in;
  FloatImage out;
  out.width = in.width / n;
  out.height = in.height / n;
  out.channels = 3;
  out.pixels.assign(size_t(out.width) * out.height * 3, 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i)
            sum += in.pixels[(size_t(y * n + j) * in.width + size_t(x * n + i)) * in.channels + c];
        out.pixels[(size_t(y) * out.width + x) * 3 + c] = float(sum / (n * n));
      }
  return out;
}

double luminance(const float* p) {
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

// Heat map of |I - R| (luminance) in units of `scale`, through the inferno colour map.
FloatImage heatMap(const FloatImage& image, const FloatImage& reference, double scale,
                   bool sqrtOfImage = false) {
  const int W = reference.width, H = reference.height;
  std::vector<float> v(size_t(W) * H);
  for (size_t k = 0; k < v.size(); ++k) {
    const double e = sqrtOfImage
                         ? std::sqrt(std::max(luminance(&image.pixels[k * image.channels]), 0.0))
                         : std::abs(luminance(&image.pixels[k * image.channels]) -
                                    luminance(&reference.pixels[k * reference.channels]));
    v[k] = float(std::clamp(e / scale, 0.0, 1.0));
  }
  return render::colorMap(v, W, H, "inferno");
}

// Text for a markdown table cell: '|' escaped (the cases name |Δ|).
std::string mdCell(const std::string& text) {
  std::string o;
  for (char c : text) {
    if (c == '|') o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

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

namespace {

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

std::string rowId(const std::string& technique, const std::string& lut, int n) {
  return technique + (lut.empty() ? "" : "_" + lut) + (n == 1 ? "_1spp" : fmt::format("_ss{}", n));
}

// The row ids in the order computeReport makes them.
std::vector<std::string> rowIds(const ReportRequest& rq) {
  const std::vector<Technique> techniques = reportTechniques(rq.params);
  std::vector<int> samples = {1};
  if (rq.params.supersample > 1) samples.push_back(rq.params.supersample);
  std::vector<std::string> ids;
  for (int n : samples)
    for (Technique t : techniques)
      if (!isLut(t)) ids.push_back(rowId(std::string(render::techniqueName(t)), "", n));
  for (const mdf::LutLayout& l : lutLayoutsOf(rq))
    for (Technique t : {Technique::LutMdf, Technique::LutWarp}) {
      if (std::find(techniques.begin(), techniques.end(), t) == techniques.end()) continue;
      for (int n : samples)
        ids.push_back(rowId(std::string(render::techniqueName(t)),
                            fmt::format("{}x{}", l.deltaRes, l.hRes), n));
    }
  return ids;
}

// A file as the report names it: relative to its directory (a reused reference may be
// elsewhere), so that the report reads the same wherever it is.
std::string inDir(const ReportData& d, const fs::path& file) {
  std::error_code ec;
  const fs::path rel = fs::proximate(file, d.dir, ec);
  return (ec ? file.filename() : rel).generic_string();
}

double gouraudSeconds(const ReportData& d) {
  for (const ReportRow& r : d.rows)
    if (r.technique == "gouraud" && r.samples == 1) return r.frameSeconds;
  return 0.0;
}

}  // namespace

ReferenceParams reportReference(const ReportParams& p) {
  ReferenceParams r;
  r.size = p.size;
  r.spp = p.spp;
  r.cells = p.cells;
  r.seed = p.seed;
  r.noShadows = false;
  return r;
}

std::vector<fs::path> outputsOf(const ReportRequest& rq) {
  std::vector<fs::path> out;
  for (const char* f : {"report.md", "report.csv", "report.json", "report.html", "plot.png",
                        "plot.svg", "contact_sheet.png"})
    out.push_back(rq.dir / f);
  if (!rq.params.noStability) out.push_back(rq.dir / "stability.md");
  for (const std::string& id : rowIds(rq)) out.push_back(rq.dir / "images" / (id + ".exr"));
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
  checkOutputPath("-o", rq.dir / "report.md");
}

#ifndef MDF_HAVE_EMBREE
ReportData computeReport(const ReportRequest&, Progress&) {
  throw std::runtime_error(
      "built without Embree: reconfigure with -DMDF_WITH_EMBREE=ON (Debian package "
      "libembree-dev)");
}
#else

namespace {

struct ReferenceFiles {
  FloatImage radiance, variance;
  fs::path path, variancePath;
  double seconds = 0;
  bool cached = false;
};

// A reference pair whose mdfbake:key is `key` (hash) and whose size is `size`, or nothing.
std::optional<ReferenceFiles> readReference(const fs::path& path, const fs::path& variancePath,
                                            const std::string& key, int size,
                                            std::string* why = nullptr) {
  auto fail = [&](std::string w) -> std::optional<ReferenceFiles> {
    if (why) *why = std::move(w);
    return std::nullopt;
  };
  if (!fs::exists(path) || !fs::exists(variancePath)) return fail("no such file");
  try {
    FloatImage a = render::readImage(path), v = render::readImage(variancePath);
    const auto it = a.attributes.find("mdfbake:key");
    const auto iv = v.attributes.find("mdfbake:key");
    if (it == a.attributes.end() || iv == v.attributes.end()) return fail("it has no mdfbake:key");
    if (it->second != key || iv->second != key)
      return fail(
          fmt::format("its parameters differ (spp {}, seed {}, cells {}, {}x{})",
                      a.attributes.count("mdfbake:spp") ? a.attributes.at("mdfbake:spp") : "?",
                      a.attributes.count("mdfbake:seed") ? a.attributes.at("mdfbake:seed") : "?",
                      a.attributes.count("mdfbake:cells") ? a.attributes.at("mdfbake:cells") : "?",
                      a.width, a.height));
    if (a.width != size || a.height != size || v.width != size || v.height != size)
      return fail(fmt::format("its size is {}x{}", a.width, a.height));
    ReferenceFiles f;
    f.radiance = std::move(a);
    f.variance = std::move(v);
    f.path = path;
    f.variancePath = variancePath;
    f.cached = true;
    return f;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

}  // namespace

ReportData computeReport(const ReportRequest& rq, Progress& progress) {
  validate(rq);
  const Scene& scene = rq.scene;
  const ReportParams& p = rq.params;
  std::vector<Technique> techniques = reportTechniques(p);
  const auto backend = render::parseGlBackend(p.gl);

  const SceneAssets assets = loadSceneAssets(scene);
  const TracedScene traced = referenceScene(scene, assets, {p.cells});
  checkMemory(fmt::format("the reference's grid ({} cells a tile)", referenceCells(traced.scene)),
              referenceVertices(traced.scene) * 40.0 +
                  double(p.size) * p.size * p.supersample * p.supersample * 16 * 4);
  std::error_code ec;
  fs::create_directories(rq.dir / "images", ec);
  if (ec)
    throw InputError(
        fmt::format("-o {}: cannot create the directory: {}", rq.dir.string(), ec.message()));

  ReportData d;
  d.sceneName = sceneLabel(scene);
  d.sceneTitle = scene.title;
  d.params = p;
  d.dir = rq.dir;
  d.exposure = float(scene.exposure);
  d.cells = referenceCells(traced.scene);
  if (!scene.environmentFile.empty()) d.read.push_back(scene.environmentFile);

  // --- the reference: given, cached by its key, or traced --------------------------------
  std::unique_ptr<render::RayScene> rays;  // built once, when a trace is needed
  // shadingOnly: the analytic normals of the pits on the smooth shape, no shadow rays (see
  // report.h): what a perfect normal map would give.
  std::unique_ptr<render::RayScene> flatRays;
  auto obtainReference = [&](int spp, uint64_t seed, bool shadingOnly = false) {
    const std::string key =
        referenceCacheKey(scene, p.size, spp, seed, p.cells) + (shadingOnly ? "shading-only;" : "");
    const std::string stem = (shadingOnly ? "reference-shading-" : "reference-") + hashHex(key);
    const fs::path path = rq.dir / (stem + ".exr"), variance = rq.dir / (stem + ".variance.exr");
    if (auto cached = readReference(path, variance, hashHex(key), p.size)) return *cached;
    ReferenceFiles f;
    f.path = path;
    f.variancePath = variance;
    render::ReferenceSettings st;
    st.width = st.height = p.size;
    st.spp = spp;
    st.seed = seed;
    progress.step(fmt::format("tracing {} spp{}", spp, shadingOnly ? ", shading only" : ""));
    st.progress = [&](double x) { return progress.update(x); };
    ReferenceRun run;
    run.cells = referenceCells(traced.scene);
    render::ReferenceScene flat;
    if (shadingOnly) {
      flat = render::shadingOnlyScene(traced.scene);
      st.shadows = false;
      run.cells = 1;
    }
    std::unique_ptr<render::RayScene>& built = shadingOnly ? flatRays : rays;
    if (!built) built = render::buildReferenceRays(shadingOnly ? flat : traced.scene);
    run.embreeBytes = built->memoryBytes();
    run.image = render::renderReference(shadingOnly ? flat : traced.scene, *built, st);
    if (run.image.cancelled) throw Interrupted();
    if (run.image.stats.nonFiniteSamples > 0)
      progress.note(fmt::format("warning: {} reference samples were not finite (a bug)",
                                run.image.stats.nonFiniteSamples));
    auto attrs = referenceAttributes(scene, traced, run, spp, seed, !shadingOnly, key);
    if (shadingOnly)
      attrs["mdfbake:content"] =
          "shading only: the pits' analytic normals on the smooth surface, no shadow rays";
    run.image.radiance.attributes = attrs;
    run.image.variance.attributes = attrs;
    run.image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
    render::writeImage(f.variancePath, run.image.variance);
    render::writeImage(f.path, run.image.radiance);  // last: its presence marks a complete pair
    d.wrote.push_back(f.variancePath);
    d.wrote.push_back(f.path);
    f.radiance = std::move(run.image.radiance);
    f.variance = std::move(run.image.variance);
    f.seconds = run.image.stats.seconds;
    return f;
  };
  std::optional<ReferenceFiles> given;
  if (!rq.referenceExr.empty()) {
    fs::path variance = rq.referenceVariance;
    if (variance.empty()) {
      variance = rq.referenceExr;
      variance.replace_extension();
      variance = variance.string() + ".variance.exr";
    }
    const std::string key = referenceKey(scene, reportReference(p));
    std::string why;
    given = readReference(rq.referenceExr, variance, key, p.size, &why);
    if (given) {
      d.referenceReused = true;
      d.read.push_back(rq.referenceExr);
      d.read.push_back(variance);
    } else {
      progress.note(fmt::format("reference {} not used: {}; tracing the report's own",
                                rq.referenceExr.string(), why));
    }
  }
  ReferenceFiles ref = given ? std::move(*given) : obtainReference(p.spp, p.seed);
  d.referenceCached = ref.cached && !d.referenceReused;
  d.reference = ref.path;
  d.referenceVariance = ref.variancePath;
  d.referenceSeconds = ref.seconds;
  {
    double sv = 0, sr = 0;
    for (size_t k = 0; k < ref.radiance.pixels.size(); ++k) {
      sv += ref.variance.pixels[k];
      sr += double(ref.radiance.pixels[k]) * ref.radiance.pixels[k];
    }
    d.referenceNoise = sr > 0 ? std::sqrt(sv / sr) : 0;
  }
  const float exposure = d.exposure;
  // The shading-only reference, with the main one's spp and seed (so that its noise is
  // alike), and how far the real geometry moves the image from it.
  std::optional<ReferenceFiles> shadingRef;
  if (traced.pits) {
    shadingRef = obtainReference(p.spp, p.seed, true);
    d.referenceShadingOnly = shadingRef->path;
    d.geometryRelRmse = compareToReference(shadingRef->radiance, ref.radiance, exposure).relRmse;
  }

  // --- the preview's techniques ---------------------------------------------------------
  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createGlContext(*backend);
  } catch (const render::GlContextError& e) {
    throw std::runtime_error(e.what());
  }
  d.gl = context->description();
  const std::vector<mdf::LutLayout> lutLayouts = lutLayoutsOf(rq);
  const size_t rowCount = rowIds(rq).size();
  progress.step("drawing");

  auto renderRows = [&](const render::PreviewSetup& base, const std::vector<Technique>& list,
                        const std::string& lut, double bakeSeconds) {
    for (int n : {1, p.supersample}) {
      render::PreviewSetup setup = base;
      setup.width = setup.height = p.size * n;
      render::PreviewRenderer renderer(*context, setup);
      using Timer = render::PreviewRenderer::FrameTimer;
      const Timer timer = p.timer == "gl"    ? Timer::GlTimerQuery
                          : p.timer == "cpu" ? Timer::CpuClock
                                             : renderer.defaultFrameTimer();
      d.gpuTimer = timer == Timer::GlTimerQuery;
      std::vector<FloatImage> drawn;
      for (Technique t : list) {
        renderer.prepare(t);
        renderer.render(t);
        drawn.push_back(renderer.readColor());
        (void)renderer.secondsPerFrame(t, 1, timer);  // warm-up
      }
      // As the preview's cost table: rounds of frames, the techniques interleaved within
      // each, the median round per technique, so that a burst of load on a shared machine
      // moves one round rather than one technique.
      const TimingRounds rounds = timingRounds(p.frames);
      std::vector<std::vector<double>> samples(list.size());
      for (int round = 0; round < rounds.rounds; ++round)
        for (size_t k = 0; k < list.size(); ++k)
          samples[k].push_back(renderer.secondsPerFrame(list[k], rounds.perRound, timer));
      for (size_t k = 0; k < list.size(); ++k) {
        const Technique t = list[k];
        std::vector<double>& v = samples[k];
        std::sort(v.begin(), v.end());
        const double frame =
            v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        const FloatImage& full = drawn[k];
        ReportRow row;
        row.technique = std::string(render::techniqueName(t));
        row.lut = lut;
        row.samples = n * n;
        row.id = rowId(row.technique, lut, n);
        row.frameSeconds = frame;
        row.bakeSeconds = bakeSeconds;
        FloatImage img = boxDown(full, n);
        img.attributes = {{"mdfbake:technique", row.technique},
                          {"mdfbake:scene", d.sceneName},
                          {"mdfbake:samples", std::to_string(n * n)},
                          {"mdfbake:gl", d.gl},
                          {"mdfbake:version", MDFBAKE_VERSION}};
        if (!lut.empty()) img.attributes["mdfbake:lut"] = lut;
        row.image = rq.dir / "images" / (row.id + ".exr");
        const ImageError e = compareToReference(img, ref.radiance, exposure);
        row.relRmse = e.relRmse;
        row.maxError = e.maxError;
        row.highlightRelRmse = e.highlightRelRmse;
        row.psnrDb = e.psnrDb;
        row.shadingRelRmse = shadingRef
                                 ? compareToReference(img, shadingRef->radiance, exposure).relRmse
                                 : e.relRmse;
        row.pixels = std::move(img);
        d.rows.push_back(std::move(row));
        advance(progress, double(d.rows.size()) / double(rowCount));
      }
      if (p.supersample == 1) break;
    }
  };
  {
    std::vector<Technique> plain;
    for (Technique t : techniques)
      if (!isLut(t)) plain.push_back(t);
    renderRows(previewSetup(scene, assets, p.size), plain, "", 0);
  }
  for (const mdf::LutLayout& layout : lutLayouts) {
    for (Technique t : {Technique::LutMdf, Technique::LutWarp}) {
      if (std::find(techniques.begin(), techniques.end(), t) == techniques.end()) continue;
      Scene s = scene;
      s.lut.deltaRes = layout.deltaRes;
      s.lut.hRes = layout.hRes;
      const auto t0 = std::chrono::steady_clock::now();
      const mdf::LutImage lut = t == Technique::LutMdf
                                    ? sceneLut(s, mdf::LutContent::Mdf, s.ex, s.ey)
                                    : sceneLut(s, mdf::LutContent::Warp, 0, 0);
      const double bake = seconds(t0);
      render::PreviewSetup setup = previewSetup(s, assets, p.size);
      (t == Technique::LutMdf ? setup.lutMdf : setup.lutWarp) = &lut;
      renderRows(setup, {t}, fmt::format("{}x{}", lut.layout.deltaRes, lut.layout.hRes), bake);
    }
  }

  // --- the reference's convergence -------------------------------------------------------
  if (!p.noConvergence) {
    uint64_t k = 1;
    for (int div : {16, 4}) {
      const int spp = p.spp / div;
      if (spp < 1) continue;
      ReferenceFiles f = obtainReference(spp, p.seed + k++);  // independent of the full one
      ConvergenceRow c;
      c.spp = spp;
      c.seconds = f.seconds;
      c.cached = f.cached;
      c.relRmse = compareToReference(f.radiance, ref.radiance, exposure).relRmse;
      d.convergence.push_back(c);
    }
    d.convergence.push_back({p.spp, ref.seconds, 0, ref.cached});
  }

  // --- stability ----------------------------------------------------------------------------
  if (!p.noStability) {
    progress.step("stability");
    const StabilityReport stab = runStabilitySweep();
    context->makeCurrent();
    const GlslStabilityReport glsl = runGlslStabilitySweep(*context);
    nlohmann::ordered_json& j = d.stability;
    j["variants"] = nlohmann::ordered_json::array();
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
    j["warps"] = nlohmann::ordered_json::array();
    for (const WarpStability& w : stab.warps)
      j["warps"].push_back({{"warp", w.warp},
                            {"cases", w.cases},
                            {"nonFinite", w.nonFinite},
                            {"forwardOfInverseDouble", w.forwardOfInverseDouble},
                            {"inverseOfForwardDouble", w.inverseOfForwardDouble},
                            {"forwardOfInverseFloat", w.forwardOfInverseFloat},
                            {"inverseOfForwardFloat", w.inverseOfForwardFloat}});
    nlohmann::ordered_json gv = nlohmann::ordered_json::array();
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

    std::string md = fmt::format(
        "# mdfbake report: {}, stability\n\nThe float-stability sweeps of MATH.md section 8, "
        "from `mdfbake report` (report.md links here).\n"
        "\n## Stability (MATH.md section 8), CPU float and double\n\n{}\n\n",
        d.sceneName, stab.description);
    md +=
        "| variant | cases | NaN/Inf float | NaN/Inf double | worst float vs double (floored) "
        "| at | on the rim | at | worst ulps | under the floor | float underflows |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const VariantStability& v : stab.variants)
      md += fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} | {} | {} |\n",
                        v.variant, v.cases, v.nonFiniteFloat, v.nonFiniteDouble, v.worstRelative,
                        mdCell(v.worstCase), v.worstRelativeRim, mdCell(v.worstCaseRim),
                        v.worstUlps, v.belowFloor, v.floatUnderflow);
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
    md += fmt::format(
        "\n## Stability in GLSL, through the preview's shader code\n\n{}\n\n"
        "| variant | cases | NaN/Inf | D < 0 | worst GLSL vs double (floored) | at | on the rim | "
        "at | libmdf float vs double, same inputs |\n|---|---|---|---|---|---|---|---|---|\n",
        glsl.description);
    for (const GlslVariantStability& v : glsl.variants)
      md += fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} |\n", v.variant,
                        v.cases, v.nonFinite, v.negative, v.worstVsDouble, mdCell(v.worstCase),
                        v.worstVsDoubleRim, mdCell(v.worstCaseRim), v.worstCpuFloatVsDouble);
    d.stabilityMarkdown = std::move(md);
    // The summary line of report.md: every case, every NaN/Inf, the worst float or GLSL
    // error against double off the rim (floored, stability.h).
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
  d.referenceRadiance = std::move(ref.radiance);
  d.referenceVarianceImage = std::move(ref.variance);
  if (shadingRef) d.referenceShadingOnlyRadiance = std::move(shadingRef->radiance);
  return d;
}

#endif  // MDF_HAVE_EMBREE

namespace {

// The verdict of the data (report/verdict.h): recomputed by each writer, the same inputs
// giving the same verdict.
Verdict reportVerdict(const ReportData& d) {
  VerdictInput in;
  for (const ReportRow& r : d.rows)
    in.rows.push_back({r.id, r.technique, r.samples, r.frameSeconds, r.relRmse, r.shadingRelRmse});
  in.hasShadingReference = !d.referenceShadingOnly.empty();
  in.geometryRelRmse = d.geometryRelRmse;
  in.budgets = reportBudgets(d.params);
  in.gpuTimer = d.gpuTimer;
  in.gl = d.gl;
  return computeVerdict(in);
}

// The heat maps' full scale: 10% of the reference's peak luminance.
double heatScale(const ReportData& d) {
  const FloatImage& ref = d.referenceRadiance;
  double maxLum = 0;
  for (size_t k = 0; k < size_t(ref.width) * ref.height; ++k)
    maxLum = std::max(maxLum, luminance(&ref.pixels[k * ref.channels]));
  return std::max(0.1 * maxLum, 1e-12);
}

// The colour bar of the heat maps as a contact-sheet cell (width × height): the ramp in
// the top half, its scale (0, half, full, in linear radiance units) below.
FloatImage colourBarCell(int width, int height, double scale, const fs::path& font) {
  using AX = render::Canvas::Align;
  const int rampH = std::max(1, height / 2);
  const int n = width;
  std::vector<float> ramp(size_t(n) * size_t(rampH));
  for (int y = 0; y < rampH; ++y)
    for (int x = 0; x < n; ++x) ramp[size_t(y) * n + x] = n > 1 ? float(x) / float(n - 1) : 0.0f;
  render::Canvas img;
  img.width = width;
  img.height = height;
  img.background = {0.12f, 0.12f, 0.12f};
  img.image(0, 0, render::colorMap(ramp, n, rampH, "inferno"));
  const int size = std::clamp(width / 10, 7, 16);
  // Three ticks where they fit side by side, else the two ends.
  std::vector<std::pair<double, AX>> ticks = {{0, AX::Left}, {1, AX::Right}};
  if (width >= 120) ticks.insert(ticks.begin() + 1, {0.5, AX::Center});
  for (const auto& [f, align] : ticks)
    img.text(int(f * (width - 1)), rampH + size + 2, fmt::format("{:.3g}", f * scale), size,
             {0.9f, 0.9f, 0.9f}, align);
  return render::rasterize(img, font);
}

std::vector<PlotPoint> plotPoints(const ReportData& d, const Verdict& v) {
  std::vector<PlotPoint> points;
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    points.push_back({r.id, 1e3 * r.frameSeconds,
                      v.geometryDominates ? r.shadingRelRmse : r.relRmse, v.pareto[k]});
  }
  return points;
}

PlotText plotText(const ReportData& d, const Verdict& v) {
  return {
      fmt::format("{}: {} against frame time, {}x{}", d.sceneName,
                  v.geometryDominates ? "shading-only rel. RMSE" : "rel. RMSE", d.params.size,
                  d.params.size),
      fmt::format("frame time, ms ({})",
                  v.timer == "gl-timer-query" ? "GL timer queries" : "CPU clock around glFinish"),
      v.geometryDominates ? "shading rel. RMSE" : "rel. RMSE"};
}

// The contact sheet: the reference, its noise, the colour bar, the shading-only reference
// (scenes with pits), then each row and its heat map against the reference the verdict
// ranks by (the shading-only one when the geometry dominates).
FloatImage contactSheet(const ReportData& d, std::string* warning) {
  const FloatImage& ref = d.referenceRadiance;
  const double scale = heatScale(d);
  const bool shading = reportVerdict(d).geometryDominates;
  const FloatImage& against = shading ? d.referenceShadingOnlyRadiance : ref;
  std::vector<FloatImage> display;
  std::vector<std::string> labels;
  display.push_back(render::toneMapToSrgb(ref, d.exposure));
  labels.push_back(fmt::format("reference {} spp", d.params.spp));
  display.push_back(heatMap(d.referenceVarianceImage, ref, scale, true));
  labels.push_back("reference noise (1 sigma)");
  display.push_back(colourBarCell(ref.width, ref.height, scale, render::defaultFontPath()));
  labels.push_back(fmt::format("heat scale 0 to {:.3g}", scale));
  if (!d.referenceShadingOnly.empty()) {
    display.push_back(render::toneMapToSrgb(d.referenceShadingOnlyRadiance, d.exposure));
    labels.push_back("shading-only reference");
  } else {  // an empty cell: the rows start on a new line of the grid
    display.push_back(FloatImage{});
    display.back().width = ref.width;
    display.back().height = ref.height;
    display.back().channels = 3;
    display.back().pixels.assign(size_t(ref.width) * ref.height * 3, 0.12f);
    labels.push_back("");
  }
  for (const ReportRow& r : d.rows) {
    display.push_back(render::toneMapToSrgb(r.pixels, d.exposure));
    labels.push_back(r.id);
    display.push_back(heatMap(r.pixels, against, scale));
    labels.push_back(shading ? fmt::format("|error| shading {:.3f}", r.shadingRelRmse)
                             : fmt::format("|error| rel {:.3f}", r.relRmse));
  }
  std::vector<render::ContactSheetCell> cells;
  for (size_t k = 0; k < display.size(); ++k) cells.push_back({&display[k], labels[k]});
  return render::makeContactSheet(
      cells, 4,
      fmt::format("{}: heat maps |L - L_ref| (luminance) against the {}reference, inferno, 0 to "
                  "{:.3g} (10% of the reference's peak)",
                  d.sceneName, shading ? "shading-only " : "", scale),
      render::defaultFontPath(), warning);
}

std::string base64(const unsigned char* data, size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t a = data[i], b = i + 1 < n ? data[i + 1] : 0, c = i + 2 < n ? data[i + 2] : 0;
    const uint32_t t = (a << 16) | (b << 8) | c;
    o += k[(t >> 18) & 63];
    o += k[(t >> 12) & 63];
    o += i + 1 < n ? k[(t >> 6) & 63] : '=';
    o += i + 2 < n ? k[t & 63] : '=';
  }
  return o;
}

// A PNG data URI of an sRGB image in [0, 1], encoded in memory (8 bits).
std::string pngDataUri(const FloatImage& img) {
  const std::vector<uint8_t> bytes =
      render::encodeImageToMemory(img, "png", {render::PixelType::UInt8});
  return "data:image/png;base64," + base64(bytes.data(), bytes.size());
}

std::string svgDataUri(const std::string& svg) {
  return "data:image/svg+xml;base64," +
         base64(reinterpret_cast<const unsigned char*>(svg.data()), svg.size());
}

// The heat maps' colour bar as SVG: the inferno ramp and five ticks of its scale.
std::string colourBarSvg(double scale) {
  const int W = 560, H = 70, x0 = 20, w = 520;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"DejaVu Sans, Verdana, sans-serif\"><defs><linearGradient id=\"g\">",
      W, H);
  std::vector<float> at(11);
  for (size_t k = 0; k < at.size(); ++k) at[k] = float(k) / 10;
  const FloatImage stops = render::colorMap(at, int(at.size()), 1, "inferno");
  for (size_t k = 0; k < at.size(); ++k) {
    auto c = [&](int i) {
      return int(std::lround(std::clamp(stops.pixels[k * 3 + size_t(i)], 0.f, 1.f) * 255));
    };
    s += fmt::format("<stop offset=\"{}\" stop-color=\"rgb({},{},{})\"/>", double(k) / 10, c(0),
                     c(1), c(2));
  }
  s += fmt::format(
      "</linearGradient></defs><rect x=\"{}\" y=\"4\" width=\"{}\" height=\"24\" "
      "fill=\"url(#g)\"/>",
      x0, w);
  for (int t = 0; t <= 4; ++t) {
    const double x = x0 + w * t / 4.0;
    s += fmt::format(
        "<line x1=\"{0}\" y1=\"28\" x2=\"{0}\" y2=\"34\" stroke=\"black\"/><text x=\"{0}\" "
        "y=\"48\" font-size=\"13\" text-anchor=\"middle\">{1:.3g}</text>",
        x, scale * t / 4);
  }
  s += fmt::format(
      "<text x=\"{}\" y=\"65\" font-size=\"12\" text-anchor=\"middle\">|L − L_ref|, luminance "
      "(linear radiance; full scale 10% of the reference's peak)</text></svg>",
      x0 + w / 2);
  return s;
}

std::string fmtMs(double seconds) {
  return fmt::format("{:.3f}", 1e3 * seconds);
}

std::string fmtRatio(double x) {
  return std::isfinite(x) ? fmt::format("{:.2f}", x) : std::string("");
}

}  // namespace

void writeReportImages(const ReportData& d, render::OutputSet& set) {
  for (const ReportRow& r : d.rows) render::writeImage(set, r.image, r.pixels);
}

void writeReportCsv(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const Verdict v = reportVerdict(d);
  std::string csv =
      "id,technique,lut,samples,frame_ms,bake_ms,rel_rmse,max_error,highlight_rel_rmse,psnr_db,"
      "shading_rel_rmse,vs_nmap,pareto,rank,image\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    csv += fmt::format(
        "{},{},{},{},{:.6g},{:.6g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.6g},{},{},{}\n", r.id,
        r.technique, r.lut, r.samples, 1e3 * r.frameSeconds, 1e3 * r.bakeSeconds, r.relRmse,
        r.maxError, r.highlightRelRmse, r.psnrDb, r.shadingRelRmse, v.vsBaseline[k],
        v.pareto[k] ? "true" : "false", v.rank[k], r.image.lexically_relative(d.dir).string());
  }
  set.addText(path, csv);
}

void writeReportJson(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  using Json = nlohmann::ordered_json;
  const double gouraud = gouraudSeconds(d);
  const Verdict v = reportVerdict(d);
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
  verdict["sentences"] = {{"ranking", v.rankingSentence},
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
  j["rows"] = Json::array();
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    j["rows"].push_back({{"id", r.id},
                         {"technique", r.technique},
                         {"lut", r.lut},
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

std::string writeReportPlot(const ReportData& d, render::OutputSet& set, const fs::path& png,
                            const fs::path& svg) {
  const Verdict v = reportVerdict(d);
  const std::vector<PlotPoint> points = plotPoints(d, v);
  std::string warning;
  const FloatImage img =
      errorTimePlotImage(points, plotText(d, v), render::defaultFontPath(), &warning);
  render::writeImage(set, png, img, {render::PixelType::UInt8, "zip"});
  set.addText(svg, errorTimePlotSvg(points, plotText(d, v)));
  return warning;
}

std::string writeReportContactSheet(const ReportData& d, render::OutputSet& set,
                                    const fs::path& path) {
  std::string warning;
  render::writeImage(set, path, contactSheet(d, &warning), {render::PixelType::UInt8, "zip"});
  return warning;
}

namespace {

// The verdict as markdown bullets (report.md's top).
std::string verdictMarkdown(const Verdict& v) {
  std::string md = "## Verdict\n\n";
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

}  // namespace

void writeReportMarkdown(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const ReportParams& p = d.params;
  const double gouraud = gouraudSeconds(d);
  const Verdict v = reportVerdict(d);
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
  md +=
      "## Error against the reference\n\n"
      "| row | technique | LUT | spp | frame ms | vs nmap | bake ms | rel. RMSE | max error | "
      "highlight rel. RMSE | PSNR dB | rel. RMSE, shading only | Pareto | rank |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    md += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.2f} | {:.4f} | {} | {} "
        "|\n",
        r.id, r.technique, r.lut, r.samples, fmtMs(r.frameSeconds), fmtRatio(v.vsBaseline[k]),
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
  md +=
      "## Cost (Kang 2010, figure 14), 1 sample per pixel\n\n| technique | ms/frame | cost vs "
      "Gouraud | cost vs nmap | FPS |\n|---|---|---|---|---|\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    if (r.samples == 1)
      md += fmt::format("| {}{} | {} | {:.3f} | {} | {:.1f} |\n", r.technique,
                        r.lut.empty() ? "" : " " + r.lut, fmtMs(r.frameSeconds),
                        gouraud > 0 ? r.frameSeconds / gouraud : NAN, fmtRatio(v.vsBaseline[k]),
                        1 / r.frameSeconds);
  }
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

void writeReportHtml(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const Verdict v = reportVerdict(d);
  const double gouraud = gouraudSeconds(d);
  auto e = [](const std::string& t) { return xmlEscape(t); };
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>mdfbake "
      "report: " +
      e(d.sceneName) +
      "</title>\n<style>body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em;max-width:"
      "1200px;color:#1a1a1a}table{border-collapse:collapse;font-size:13px;margin:1em "
      "0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}td:first-child,th:first-"
      "child{text-align:left}tr.pareto td{background:#fde8e4}img{max-width:100%;display:block;"
      "margin:1em 0}li{margin:.3em 0}</style>\n</head><body>\n";
  h += "<h1>mdfbake report: " + e(d.sceneName) + "</h1>\n<p>" + e(d.sceneTitle) + "</p>\n";
  h += "<h2>Verdict</h2>\n<ul>\n<li>" + e(v.rankingSentence) + "</li>\n";
  h += "<li>" + e(v.frontSentence) + "</li>\n";
  for (const std::string& b : v.budgetSentences) h += "<li>" + e(b) + "</li>\n";
  h += "<li>" + e(v.timerSentence) + "</li>\n</ul>\n";
  if (!d.stability.is_null())
    h += fmt::format(
        "<p><b>Stability</b> (MATH.md section 8): {} cases, {} NaN/Inf, worst error against "
        "double off the rim {:.3g} ({}); the sweeps are in <a "
        "href=\"stability.md\">stability.md</a>.</p>\n",
        d.stabilityCases, d.stabilityNonFinite, d.stabilityWorst, e(d.stabilityWorstAt));
  h += "<h2>Error against frame time</h2>\n<img alt=\"plot\" src=\"" +
       svgDataUri(errorTimePlotSvg(plotPoints(d, v), plotText(d, v))) + "\">\n";
  h += fmt::format(
      "<h2>Rows</h2>\n<p>Image {0}x{0}; reference {1} spp; preview {2}. Pareto and rank by "
      "{3}; Pareto rows shaded.</p>\n<table><tr><th>row</th><th>frame ms</th><th>vs "
      "nmap</th><th>vs Gouraud</th><th>bake ms</th><th>rel. RMSE</th><th>shading "
      "rel. RMSE</th><th>max error</th><th>highlight rel. RMSE</th><th>PSNR "
      "dB</th><th>Pareto</th><th>rank</th></tr>\n",
      d.params.size, d.params.spp, e(d.gl), v.rankedBy);
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    h += fmt::format(
        "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4f}</td><td>{:.4f}"
        "</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.2f}</td><td>{}</td><td>{}</td></tr>\n",
        v.pareto[k] ? " class=\"pareto\"" : "", e(r.id), fmtMs(r.frameSeconds),
        fmtRatio(v.vsBaseline[k]), fmtRatio(gouraud > 0 ? r.frameSeconds / gouraud : NAN),
        r.bakeSeconds > 0 ? fmt::format("{:.1f}", 1e3 * r.bakeSeconds) : "", r.relRmse,
        r.shadingRelRmse, r.maxError, r.highlightRelRmse, r.psnrDb, v.pareto[k] ? "yes" : "",
        v.rank[k]);
  }
  h += "</table>\n";
  if (!d.referenceShadingOnly.empty())
    h += fmt::format(
        "<p>The real geometry (parallax, masking, shadows) moves the reference {:.4f} (rel. "
        "RMSE) from the shading-only reference, what an exact normal map gives.</p>\n",
        d.geometryRelRmse);
  if (!d.convergence.empty()) {
    h += "<h2>The reference's convergence</h2>\n<table><tr><th>spp</th><th>seconds</th><th>rel. "
         "RMSE against the final</th></tr>\n";
    for (const ConvergenceRow& c : d.convergence)
      h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", c.spp,
                       c.cached ? std::string("(cached)") : fmt::format("{:.2f}", c.seconds),
                       c.spp == d.params.spp ? "—" : fmt::format("{:.4f}", c.relRmse));
    h += "</table>\n";
  }
  std::string warning;
  const FloatImage sheet = contactSheet(d, &warning);
  // Small sheets (small reports) enlarged up to 4×, pixels kept sharp.
  const int zoom = std::clamp(1100 / std::max(sheet.width, 1), 1, 4);
  h += fmt::format(
      "<h2>Images and error heat maps</h2>\n<img alt=\"colour bar\" src=\"{}\">\n<img "
      "alt=\"contact sheet\" style=\"width:{}px;image-rendering:pixelated\" src=\"{}\">\n",
      svgDataUri(colourBarSvg(heatScale(d))), zoom * sheet.width, pngDataUri(sheet));
  // Sets the title to "images-ok N" once every image has decoded (a test reads it).
  h += "<script>window.addEventListener('load',function(){var "
       "im=document.images,ok=im.length>0;for(var "
       "i=0;i<im.length;i++)if(!im[i].complete||im[i].naturalWidth===0)ok=false;document.title=ok?"
       "'images-ok '+im.length:'images-broken';});</script>\n</body></html>\n";
  set.addText(path, h);
}

StageResult runReport(const ReportRequest& rq, Progress& progress) {
  const ReportData d = computeReport(rq, progress);
  progress.step("writing");
  render::OutputSet set;
  writeReportImages(d, set);
  writeReportCsv(d, set, rq.dir / "report.csv");
  writeReportJson(d, set, rq.dir / "report.json");
  const std::string warning = writeReportPlot(d, set, rq.dir / "plot.png", rq.dir / "plot.svg");
  if (!warning.empty()) progress.note(warning);
  writeReportContactSheet(d, set, rq.dir / "contact_sheet.png");
  writeReportStability(d, set, rq.dir / "stability.md");
  writeReportHtml(d, set, rq.dir / "report.html");
  writeReportMarkdown(d, set, rq.dir / "report.md");
  commitOutputs(set);  // an interrupt here is the stage's Interrupted; the old set stays whole
  StageResult result;
  result.wrote = d.wrote;
  for (const fs::path& f : outputsOf(rq)) result.wrote.push_back(f);
  result.read = d.read;
  const Verdict v = reportVerdict(d);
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
