// mdfbake report (report.h): the reference against the preview's techniques.
#include "report/report.h"
#include "common.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <optional>

#include "preview_setup.h"
#include "render/atomic_file.h"
#include "render/contact_sheet.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/reference.h"
#include "report/glsl_sweep.h"
#include "report/plot.h"
#include "report/scene_reference.h"
#include "report/stability.h"

namespace cli {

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
  OIIO::ImageBuf buf(OIIO::ImageSpec(W, H, 1, OIIO::TypeDesc::FLOAT));
  buf.set_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, v.data());
  OIIO::ImageBuf c = OIIO::ImageBufAlgo::color_map(buf, 0, "inferno");
  FloatImage out;
  out.width = W;
  out.height = H;
  out.channels = 3;
  out.pixels.resize(size_t(W) * H * 3);
  c.get_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, out.pixels.data());
  return out;
}

struct ReferenceFiles {
  FloatImage radiance, variance;
  std::filesystem::path path, variancePath;
  double seconds = 0;
  bool cached = false;
};

// Text for a markdown table cell: '|' escaped (the cases name |Δ|).
std::string mdCell(const std::string& text) {
  std::string o;
  for (char c : text) {
    if (c == '|') o += '\\';
    o += c;
  }
  return o;
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null";
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  render::writeTextAtomically(path, text);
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

ReportResult runReport(const ReportRequest& rq) {
  const Scene& scene = rq.scene;
  if (rq.size < 8 || rq.size > 4096)
    throw UsageError(fmt::format("--size {}: must be 8 to 4096", rq.size));
  if (rq.spp < 1) throw UsageError(fmt::format("--spp {}: at least 1", rq.spp));
  if (rq.supersample < 1 || rq.supersample > 8 || rq.size * rq.supersample > 8192)
    throw UsageError(fmt::format("--supersample {}: 1 to 8, and size x supersample at most 8192",
                                 rq.supersample));
  if (rq.frames < 1) throw UsageError(fmt::format("--frames {}: at least 1", rq.frames));
  if (rq.outputDir.empty()) throw UsageError("-o: give the report's directory");
  const auto backend = render::parseGlBackend(rq.gl);
  if (!backend) throw UsageError("--gl " + rq.gl + ": one of osmesa, egl, auto");
  for (const mdf::LutLayout& l : rq.lutResolutions)
    if (l.deltaRes < 1 || l.deltaRes > 512 || l.hRes < 2 || l.hRes > 1024)
      throw UsageError(fmt::format("--lut-resolutions {}x{}: need 1 <= M <= 512 and 2 <= N <= 1024",
                                   l.deltaRes, l.hRes));
  const auto lutVariant = mdf::parseVariant(scene.lut.variant);
  std::vector<Technique> techniques = rq.techniques;
  if (techniques.empty())
    techniques.assign(render::kAllTechniques.begin(), render::kAllTechniques.end());
  const bool wantLutWarp = std::count(techniques.begin(), techniques.end(), Technique::LutWarp) > 0;
  if (wantLutWarp && *lutVariant != mdf::Variant::Mdf && *lutVariant != mdf::Variant::MdfJacobian)
    throw UsageError("lut-warp shades mdf or mdf-jacobian: set lut.variant to one of them");

  const SceneAssets assets = loadSceneAssets(scene);
  const TracedScene traced = referenceScene(scene, assets, {rq.cellsPerTile});
  checkMemory(fmt::format("the reference's grid ({} cells a tile)", traced.scene.surface.cells()),
              std::pow(traced.scene.surface.cells() * traced.scene.surface.tilesX + 1, 2) * 40.0 +
                  double(rq.size) * rq.size * rq.supersample * rq.supersample * 16 * 4);
  std::error_code ec;
  std::filesystem::create_directories(rq.outputDir / "images", ec);
  if (ec)
    throw UsageError(
        fmt::format("-o {}: cannot create the directory: {}", rq.outputDir.string(), ec.message()));
  checkOutputPath("-o", rq.outputDir / "report.md");

  ReportResult res;
  const std::string note = "mdfbake report";

  // --- the reference, cached by its key -----------------------------------------------
  std::unique_ptr<render::RayScene> rays;  // built once, when a render is needed
  // shadingOnly: the analytic normals of the pits on the flat plane, no shadow rays (see
  // report.h): what a perfect normal map would give.
  std::unique_ptr<render::RayScene> flatRays;
  auto obtainReference = [&](int spp, uint64_t seed, bool shadingOnly = false) {
    ReferenceFiles f;
    const std::string key = referenceCacheKey(scene, rq.size, spp, seed, rq.cellsPerTile) +
                            (shadingOnly ? "shading-only;" : "");
    const std::string stem = (shadingOnly ? "reference-shading-" : "reference-") + hashHex(key);
    f.path = rq.outputDir / (stem + ".exr");
    f.variancePath = rq.outputDir / (stem + ".variance.exr");
    if (std::filesystem::exists(f.path) && std::filesystem::exists(f.variancePath)) {
      try {
        FloatImage a = render::readImage(f.path), v = render::readImage(f.variancePath);
        const auto it = a.attributes.find("mdfbake:key");
        const auto iv = v.attributes.find("mdfbake:key");
        if (it != a.attributes.end() && it->second == key && iv != v.attributes.end() &&
            iv->second == key && a.width == rq.size && a.height == rq.size && v.width == rq.size) {
          f.radiance = std::move(a);
          f.variance = std::move(v);
          f.cached = true;
          const auto s = f.radiance.attributes.find("mdfbake:seconds");
          f.seconds = s == f.radiance.attributes.end() ? 0 : std::stod(s->second);
          return f;
        }
      } catch (const std::exception&) {
        // Unreadable or foreign: rendered again below.
      }
    }
    render::ReferenceSettings st;
    st.width = st.height = rq.size;
    st.spp = spp;
    st.seed = seed;
    Progress progress(fmt::format("reference {}x{} {} spp", rq.size, rq.size, spp), rq.quiet);
    st.progress = [&](double x) { return progress.update(x); };
    ReferenceRun run;
    run.cells = traced.scene.surface.cells();
    render::ReferenceScene flat;
    if (shadingOnly) {
      flat = traced.scene;
      flat.surface.field.height = nullptr;  // the plane z = 0; the normals stay
      flat.surface.cellsPerTile = 1;
      st.shadows = false;
      run.cells = 1;
    }
    std::unique_ptr<render::RayScene>& built = shadingOnly ? flatRays : rays;
    if (!built) {
      const auto t0 = std::chrono::steady_clock::now();
      built = render::buildPlaneScene(shadingOnly ? flat.surface : traced.scene.surface);
      run.buildSeconds = seconds(t0);
    }
    run.embreeBytes = built->memoryBytes();
    run.image = render::renderReference(shadingOnly ? flat : traced.scene, *built, st);
    progress.finish();
    if (run.image.cancelled || interrupted()) throw std::runtime_error("interrupted");
    if (run.image.stats.nonFiniteSamples > 0 && !rq.quiet)
      std::fprintf(stderr, "%s: warning: %llu reference samples were not finite (a bug)\n",
                   note.c_str(), static_cast<unsigned long long>(run.image.stats.nonFiniteSamples));
    auto attrs = referenceAttributes(scene, traced, run, spp, seed, !shadingOnly, key);
    if (shadingOnly)
      attrs["mdfbake:content"] =
          "shading only: the pits' analytic normals on the flat plane, no shadow rays";
    run.image.radiance.attributes = attrs;
    run.image.variance.attributes = attrs;
    run.image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
    render::writeImage(f.variancePath, run.image.variance);
    render::writeImage(f.path, run.image.radiance);  // last: its presence marks a complete pair
    f.radiance = std::move(run.image.radiance);
    f.variance = std::move(run.image.variance);
    f.seconds = run.image.stats.seconds;
    return f;
  };
  ReferenceFiles ref = obtainReference(rq.spp, rq.seed);
  res.referenceCached = ref.cached;
  res.reference = ref.path;
  res.referenceVariance = ref.variancePath;
  res.referenceSeconds = ref.seconds;
  if (!rq.quiet)
    std::fprintf(stderr, "%s: reference %s (%s)\n", note.c_str(), ref.path.c_str(),
                 ref.cached ? "cached" : fmt::format("rendered in {:.2f} s", ref.seconds).c_str());
  {
    double sv = 0, sr = 0;
    for (size_t k = 0; k < ref.radiance.pixels.size(); ++k) {
      sv += ref.variance.pixels[k];
      sr += double(ref.radiance.pixels[k]) * ref.radiance.pixels[k];
    }
    res.referenceNoise = sr > 0 ? std::sqrt(sv / sr) : 0;
  }
  const float exposure = float(scene.exposure);
  // The shading-only reference, with the main one's spp and seed (so that its noise is
  // alike), and how far the real geometry moves the image from it.
  std::optional<ReferenceFiles> shadingRef;
  if (traced.pits) {
    shadingRef = obtainReference(rq.spp, rq.seed, true);
    res.referenceShadingOnly = shadingRef->path;
    res.geometryRelRmse = compareToReference(shadingRef->radiance, ref.radiance, exposure).relRmse;
  }

  // --- the preview's techniques ---------------------------------------------------------
  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createGlContext(*backend);
  } catch (const render::GlContextError& e) {
    throw std::runtime_error(e.what());
  }
  res.gl = context->description();
  std::vector<mdf::LutLayout> lutLayouts = rq.lutResolutions;
  if (lutLayouts.empty()) lutLayouts.push_back({int(scene.lut.deltaRes), int(scene.lut.hRes)});
  // Gouraud always, as the baseline of the cost table.
  if (std::find(techniques.begin(), techniques.end(), Technique::Gouraud) == techniques.end())
    techniques.insert(techniques.begin(), Technique::Gouraud);

  std::vector<FloatImage> images;  // per row, at the output size
  auto renderRows = [&](const render::PreviewSetup& base, const std::vector<Technique>& list,
                        const std::string& lut, double bakeSeconds) {
    for (int n : {1, rq.supersample}) {
      render::PreviewSetup setup = base;
      setup.width = setup.height = rq.size * n;
      render::PreviewRenderer renderer(*context, setup);
      for (Technique t : list) {
        renderer.prepare(t);
        renderer.render(t);
        FloatImage full = renderer.readColor();
        (void)renderer.secondsPerFrame(t, 1);  // warm-up
        const double frame = renderer.secondsPerFrame(t, rq.frames);
        ReportRow row;
        row.technique = std::string(render::techniqueName(t));
        row.lut = lut;
        row.samples = n * n;
        row.id = row.technique + (lut.empty() ? "" : "_" + lut) +
                 (n == 1 ? "_1spp" : fmt::format("_ss{}", n));
        row.frameSeconds = frame;
        row.bakeSeconds = bakeSeconds;
        FloatImage img = boxDown(full, n);
        img.attributes = {{"mdfbake:technique", row.technique},
                          {"mdfbake:scene", scene.name},
                          {"mdfbake:samples", std::to_string(n * n)},
                          {"mdfbake:gl", res.gl},
                          {"mdfbake:version", MDFBAKE_VERSION}};
        if (!lut.empty()) img.attributes["mdfbake:lut"] = lut;
        row.image = rq.outputDir / "images" / (row.id + ".exr");
        render::writeImage(row.image, img);
        const ImageError e = compareToReference(img, ref.radiance, exposure);
        row.relRmse = e.relRmse;
        row.maxError = e.maxError;
        row.highlightRelRmse = e.highlightRelRmse;
        row.psnrDb = e.psnrDb;
        row.shadingRelRmse = shadingRef
                                 ? compareToReference(img, shadingRef->radiance, exposure).relRmse
                                 : e.relRmse;
        res.rows.push_back(row);
        images.push_back(std::move(img));
      }
      if (rq.supersample == 1) break;
    }
  };
  {
    std::vector<Technique> plain;
    for (Technique t : techniques)
      if (t != Technique::LutMdf && t != Technique::LutWarp) plain.push_back(t);
    Progress progress("preview techniques", rq.quiet);
    renderRows(previewSetup(scene, assets, rq.size), plain, "", 0);
    progress.finish();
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
      render::PreviewSetup setup = previewSetup(s, assets, rq.size);
      (t == Technique::LutMdf ? setup.lutMdf : setup.lutWarp) = &lut;
      renderRows(setup, {t}, fmt::format("{}x{}", lut.layout.deltaRes, lut.layout.hRes), bake);
    }
  }

  // --- the reference's convergence -------------------------------------------------------
  if (rq.convergence) {
    uint64_t k = 1;
    for (int div : {16, 4}) {
      const int spp = rq.spp / div;
      if (spp < 1) continue;
      ReferenceFiles f = obtainReference(spp, rq.seed + k++);  // independent of the full one
      ConvergenceRow c;
      c.spp = spp;
      c.seconds = f.seconds;
      c.cached = f.cached;
      c.relRmse = compareToReference(f.radiance, ref.radiance, exposure).relRmse;
      res.convergence.push_back(c);
    }
    res.convergence.push_back({rq.spp, ref.seconds, 0, ref.cached});
  }

  // --- stability ----------------------------------------------------------------------------
  std::optional<StabilityReport> stab;
  std::optional<GlslStabilityReport> glslStab;
  if (rq.stability) {
    stab = runStabilitySweep();
    context->makeCurrent();
    glslStab = runGlslStabilitySweep(*context);
  }

  // --- outputs --------------------------------------------------------------------------------
  const double gouraud = [&] {
    for (const ReportRow& r : res.rows)
      if (r.technique == "gouraud" && r.samples == 1) return r.frameSeconds;
    return 0.0;
  }();
  res.csv = rq.outputDir / "report.csv";
  {
    std::string csv =
        "id,technique,lut,samples,frame_ms,bake_ms,rel_rmse,max_error,highlight_rel_rmse,psnr_db,"
        "shading_rel_rmse,image\n";
    for (const ReportRow& r : res.rows)
      csv += fmt::format("{},{},{},{},{:.6g},{:.6g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{}\n", r.id,
                         r.technique, r.lut, r.samples, 1e3 * r.frameSeconds, 1e3 * r.bakeSeconds,
                         r.relRmse, r.maxError, r.highlightRelRmse, r.psnrDb, r.shadingRelRmse,
                         std::filesystem::relative(r.image, rq.outputDir).string());
    writeText(res.csv, csv);
  }
  res.json = rq.outputDir / "report.json";
  {
    std::string j = fmt::format(
        "{{\"command\":\"report\",\"scene\":{},\"size\":{},\"spp\":{},\"seed\":{},\"gl\":{},"
        "\"reference\":{{\"file\":{},"
        "\"variance\":{},\"cached\":{},\"seconds\":{},\"noiseRelRmse\":{},\"cells\":{},"
        "\"shadingOnlyFile\":{},\"geometryRelRmse\":{}}},\"rows\":[",
        jsonString(scene.name), rq.size, rq.spp, rq.seed, jsonString(res.gl),
        jsonString(ref.path.filename().string()), jsonString(ref.variancePath.filename().string()),
        ref.cached ? "true" : "false", num(ref.seconds), num(res.referenceNoise),
        traced.scene.surface.cells(),
        shadingRef ? jsonString(shadingRef->path.filename().string()) : "null",
        shadingRef ? num(res.geometryRelRmse) : "null");
    for (size_t k = 0; k < res.rows.size(); ++k) {
      const ReportRow& r = res.rows[k];
      j += fmt::format(
          "{}{{\"id\":{},\"technique\":{},\"lut\":{},\"samples\":{},\"frameMs\":{},\"bakeMs\":{},"
          "\"relRmse\":{},"
          "\"maxError\":{},\"highlightRelRmse\":{},\"psnrDb\":{},\"shadingRelRmse\":{},"
          "\"costVsGouraud\":{}}}",
          k ? "," : "", jsonString(r.id), jsonString(r.technique), jsonString(r.lut), r.samples,
          num(1e3 * r.frameSeconds), num(1e3 * r.bakeSeconds), num(r.relRmse), num(r.maxError),
          num(r.highlightRelRmse), num(r.psnrDb), num(r.shadingRelRmse),
          num(gouraud > 0 ? r.frameSeconds / gouraud : NAN));
    }
    j += "],\"convergence\":[";
    for (size_t k = 0; k < res.convergence.size(); ++k)
      j += fmt::format("{}{{\"spp\":{},\"seconds\":{},\"relRmse\":{},\"cached\":{}}}", k ? "," : "",
                       res.convergence[k].spp, num(res.convergence[k].seconds),
                       num(res.convergence[k].relRmse),
                       res.convergence[k].cached ? "true" : "false");
    j += "]";
    if (stab) {
      j += ",\"stability\":{\"variants\":[";
      for (size_t k = 0; k < stab->variants.size(); ++k) {
        const VariantStability& v = stab->variants[k];
        j += fmt::format(
            "{}{{\"variant\":{},\"cases\":{},\"nonFiniteFloat\":{},\"nonFiniteDouble\":{},"
            "\"worstFloatVsDouble\":{},\"worstCase\":{},\"worstFloatVsDoubleRim\":{},"
            "\"worstCaseRim\":{},\"worstUlps\":{},\"belowFloor\":{},\"floatUnderflow\":{}}}",
            k ? "," : "", jsonString(v.variant), v.cases, v.nonFiniteFloat, v.nonFiniteDouble,
            num(v.worstRelative), jsonString(v.worstCase), num(v.worstRelativeRim),
            jsonString(v.worstCaseRim), num(v.worstUlps), v.belowFloor, v.floatUnderflow);
      }
      j += "],\"warps\":[";
      for (size_t k = 0; k < stab->warps.size(); ++k) {
        const WarpStability& w = stab->warps[k];
        j += fmt::format(
            "{}{{\"warp\":{},\"cases\":{},\"nonFinite\":{},\"forwardOfInverseDouble\":{},"
            "\"inverseOfForwardDouble\":{},\"forwardOfInverseFloat\":{},"
            "\"inverseOfForwardFloat\":{}}}",
            k ? "," : "", jsonString(w.warp), w.cases, w.nonFinite, num(w.forwardOfInverseDouble),
            num(w.inverseOfForwardDouble), num(w.forwardOfInverseFloat),
            num(w.inverseOfForwardFloat));
      }
      j += "]";
      if (glslStab) {
        j += fmt::format(",\"glsl\":{{\"gl\":{},\"variants\":[", jsonString(glslStab->gl));
        for (size_t k = 0; k < glslStab->variants.size(); ++k) {
          const GlslVariantStability& v = glslStab->variants[k];
          j += fmt::format(
              "{}{{\"variant\":{},\"cases\":{},\"nonFinite\":{},\"negative\":{},"
              "\"worstVsDouble\":{},\"worstCase\":{},\"worstVsDoubleRim\":{},\"worstCaseRim\":{},"
              "\"worstCpuFloatVsDouble\":{}}}",
              k ? "," : "", jsonString(v.variant), v.cases, v.nonFinite, v.negative,
              num(v.worstVsDouble), jsonString(v.worstCase), num(v.worstVsDoubleRim),
              jsonString(v.worstCaseRim), num(v.worstCpuFloatVsDouble));
        }
        j += "]}";
      }
      j += fmt::format(",\"brdfCases\":{},\"brdfNonFinite\":{},\"brdfBelowHorizonNonZero\":{}}}",
                       stab->brdfCases, stab->brdfNonFinite, stab->brdfBelowHorizonNonZero);
    }
    j += "}\n";
    writeText(res.json, j);
  }

  // Plot: error against frame time, a point per row.
  res.plot = rq.outputDir / "plot.png";
  std::vector<PlotPoint> points;
  for (const ReportRow& r : res.rows) points.push_back({r.id, r.frameSeconds * 1e3, r.relRmse});
  std::string warning;
  const auto font = render::defaultFontPath();
  writeErrorTimePlot(
      res.plot, points,
      fmt::format("{}: relative RMSE against the reference, {}x{}", scene.name, rq.size, rq.size),
      "frame time, ms (llvmpipe or GPU as in report.md)", "rel. RMSE", font, &warning);
  if (!warning.empty() && !rq.quiet)
    std::fprintf(stderr, "%s: %s\n", note.c_str(), warning.c_str());

  // Contact sheet: the reference and its noise, then each row and its error heat map.
  {
    double maxLum = 0;
    for (size_t k = 0; k < size_t(rq.size) * rq.size; ++k)
      maxLum = std::max(maxLum, luminance(&ref.radiance.pixels[k * 3]));
    const double scale = std::max(0.1 * maxLum, 1e-12);
    std::vector<FloatImage> display;
    std::vector<std::string> labels;
    display.push_back(render::toneMapToSrgb(ref.radiance, exposure));
    labels.push_back(fmt::format("reference {} spp", rq.spp));
    display.push_back(heatMap(ref.variance, ref.radiance, scale, true));
    labels.push_back("reference noise (1 sigma)");
    for (size_t k = 0; k < res.rows.size(); ++k) {
      display.push_back(render::toneMapToSrgb(images[k], exposure));
      labels.push_back(res.rows[k].id);
      display.push_back(heatMap(images[k], ref.radiance, scale));
      labels.push_back(fmt::format("|error| rel {:.3f}", res.rows[k].relRmse));
    }
    std::vector<render::ContactSheetCell> cells;
    for (size_t k = 0; k < display.size(); ++k) cells.push_back({&display[k], labels[k]});
    std::string w;
    const FloatImage sheet = render::makeContactSheet(
        cells, 4,
        fmt::format(
            "{}: heat maps |L - L_ref| (luminance), full scale = 10% of the reference's peak",
            scene.name),
        font, &w);
    res.contactSheet = rq.outputDir / "contact_sheet.png";
    render::writeImage(res.contactSheet, sheet, {render::PixelType::UInt8, "zip"});
  }

  // report.md
  res.markdown = rq.outputDir / "report.md";
  {
    std::string md = fmt::format("# mdfbake report: {}\n\n{}\n\n", scene.name, scene.title);
    md += fmt::format(
        "- image {}x{}; reference {} spp, seed {}, {} grid cells a tile ({}), {}: `{}` ({})\n- "
        "preview: {}; frame "
        "times: the mean of {} frames by the CPU clock around glFinish, at the size drawn "
        "(supersampled "
        "rows draw {}x{})\n- reference noise (its own rel. RMSE, sqrt(Σ var)/sqrt(Σ R²)): "
        "{:.4g}\n\n",
        rq.size, rq.size, rq.spp, rq.seed, traced.scene.surface.cells(),
        render::RayScene::backendName(), ref.cached ? "cached" : "rendered",
        ref.path.filename().string(), ref.cached ? "cached" : fmt::format("{:.2f} s", ref.seconds),
        res.gl, rq.frames, rq.size * rq.supersample, rq.size * rq.supersample, res.referenceNoise);
    md +=
        "## Error against the reference\n\n"
        "| row | technique | LUT | spp | frame ms | bake ms | rel. RMSE | max error | highlight "
        "rel. RMSE | PSNR dB | rel. RMSE, shading only |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const ReportRow& r : res.rows)
      md += fmt::format(
          "| {} | {} | {} | {} | {:.3f} | {} | {:.4f} | {:.4f} | {:.4f} | {:.2f} | {:.4f} |\n",
          r.id, r.technique, r.lut.empty() ? "" : r.lut, r.samples, 1e3 * r.frameSeconds,
          r.bakeSeconds > 0 ? fmt::format("{:.1f}", 1e3 * r.bakeSeconds) : "", r.relRmse,
          r.maxError, r.highlightRelRmse, r.psnrDb, r.shadingRelRmse);
    md +=
        "\nrel. RMSE = sqrt(Σ(I−R)²)/sqrt(Σ R²) over pixels and channels; max error = max|I−R| / "
        "max R; highlight: "
        "pixels whose reference luminance exceeds 10% of its peak; PSNR of the tone-mapped images "
        "(Reinhard, sRGB, "
        "the scene's exposure). `ssN` rows: N×N samples a pixel, box-filtered. The images are in "
        "`images/`.\n\n";
    if (shadingRef)
      md += fmt::format(
          "**Shading only**: rel. RMSE against `{}`, the same scene traced on the flat plane (no "
          "pits carved, no shadow rays) and shaded with the pits' analytic normals, i.e. what an "
          "exact, unfiltered normal map gives: the error of the shading model and its filtering "
          "alone. The real geometry moves the reference {:.4f} (rel. RMSE) from it: parallax (a "
          "pit "
          "wall seen at an angle covers other pixels than its footprint, the near wall hides), "
          "masking and shadows, which no per-pixel normal-map technique models. Where that "
          "number is large (deep pits a few pixels or more across, an oblique view), the first "
          "rel. RMSE column measures the geometry more than the technique.\n\n",
          shadingRef->path.filename().string(), res.geometryRelRmse);
    md +=
        "## Cost (Kang 2010, figure 14), 1 sample per pixel\n\n| technique | ms/frame | cost vs "
        "Gouraud | FPS |\n"
        "|---|---|---|---|\n";
    for (const ReportRow& r : res.rows)
      if (r.samples == 1)
        md += fmt::format("| {}{} | {:.3f} | {:.3f} | {:.1f} |\n", r.technique,
                          r.lut.empty() ? "" : " " + r.lut, 1e3 * r.frameSeconds,
                          gouraud > 0 ? r.frameSeconds / gouraud : NAN, 1 / r.frameSeconds);
    if (!res.convergence.empty()) {
      md +=
          "\n## The reference's convergence\n\nAgainst the final reference (whose own noise, "
          "above, is a floor). "
          "Lower counts use other seeds.\n\n| spp | seconds | rel. RMSE |\n|---|---|---|\n";
      for (const ConvergenceRow& c : res.convergence)
        md += fmt::format("| {} | {:.2f}{} | {} |\n", c.spp, c.seconds, c.cached ? " (cached)" : "",
                          c.spp == rq.spp ? "—" : fmt::format("{:.4f}", c.relRmse));
    }
    if (stab) {
      md += fmt::format(
          "\n## Stability (MATH.md section 8), CPU float and double\n\n{}\n\n"
          "| variant | cases | NaN/Inf float | NaN/Inf double | worst float vs double (floored) "
          "| at | on the rim | at | worst ulps | under the floor | float underflows |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|\n",
          stab->description);
      for (const VariantStability& v : stab->variants)
        md += fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} | {} | {} |\n",
                          v.variant, v.cases, v.nonFiniteFloat, v.nonFiniteDouble, v.worstRelative,
                          mdCell(v.worstCase), v.worstRelativeRim, mdCell(v.worstCaseRim),
                          v.worstUlps, v.belowFloor, v.floatUnderflow);
      md +=
          "\n| warp | cases | NaN/Inf | T(T⁻¹(q)) double | T⁻¹(T(p)) double | T(T⁻¹(q)) float | "
          "T⁻¹(T(p)) float "
          "|\n|---|---|---|---|---|---|---|\n";
      for (const WarpStability& w : stab->warps)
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
          stab->brdfCases, stab->brdfNonFinite, stab->brdfBelowHorizonNonZero);
      if (glslStab) {
        md += fmt::format(
            "\n## Stability in GLSL, through the preview's shader code\n\n{}\n\n"
            "| variant | cases | NaN/Inf | D < 0 | worst GLSL vs double (floored) | at | on the "
            "rim | "
            "at | libmdf float vs double, same inputs |\n|---|---|---|---|---|---|---|---|---|\n",
            glslStab->description);
        for (const GlslVariantStability& v : glslStab->variants)
          md +=
              fmt::format("| {} | {} | {} | {} | {:.3g} | {} | {:.3g} | {} | {:.3g} |\n", v.variant,
                          v.cases, v.nonFinite, v.negative, v.worstVsDouble, mdCell(v.worstCase),
                          v.worstVsDoubleRim, mdCell(v.worstCaseRim), v.worstCpuFloatVsDouble);
      }
    }
    md +=
        "\n## Files\n\n`report.csv`, `report.json`, `plot.png` (rel. RMSE against frame time, log "
        "axes, Pareto "
        "front in red), `contact_sheet.png` (each row and its error heat map), `images/`, the "
        "reference EXRs.\n";
    writeText(res.markdown, md);
  }
  return res;
}

}  // namespace cli
