// The preview stage (bake/preview.h).
#include "bake/preview.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <set>
#include <tuple>

#include "files/atomic_file.h"
#include "gl/gl_context.h"
#include "gl/preview_renderer.h"
#include "mdf/lut.h"
#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"
#include "preview_setup.h"
#include "stage_util.h"

namespace bake {

using render::Technique;

namespace {

// The scene as the request draws it: the parameters' size, the other stages' files.
Scene drawnScene(const PreviewRequest& rq) {
  Scene s = rq.scene;
  if (rq.params.size) s.size = rq.params.size;
  if (!rq.normalMap.empty()) {
    s.normalMapFile = rq.normalMap;
    s.pits.reset();
  }
  if (!rq.lutMdf.empty()) s.lutMdfFile = rq.lutMdf;
  if (!rq.lutWarp.empty()) s.lutWarpFile = rq.lutWarp;
  return s;
}

std::vector<SceneVariation> variationsOf(const Scene& s) {
  std::vector<SceneVariation> v = s.variations;
  if (v.empty()) v.push_back({"", s.ex, s.ey});
  return v;
}

// gltf-aniso's per-texel material (render::PreviewSetup::gltfMap: roughness, strength,
// direction cos and sin in tangent space) from the export's two PNGs as an engine reads
// them (KHR_materials_anisotropy): roughness = G of metallicRoughness, strength = B of the
// anisotropy texture times anisotropyStrength, direction = RG * 2 - 1 turned by
// anisotropyRotation, the two factors from the file's mdfbake: attributes (glTF's
// defaults, 1 and 0, without them); its attribute mdfbake:fit (the export's fit) kept.
render::FloatImage gltfMapOf(const fs::path& roughnessPng, const fs::path& anisotropyPng) {
  const render::FloatImage rough = render::readImage(roughnessPng);
  const render::FloatImage aniso = render::readImage(anisotropyPng);
  if (rough.channels < 3 || aniso.channels < 3)
    throw InputError(fmt::format("{}, {}: the glTF maps need 3 channels (RGB)",
                                 roughnessPng.string(), anisotropyPng.string()));
  if (rough.width != aniso.width || rough.height != aniso.height)
    throw InputError(fmt::format("{} is {}x{} and {} is {}x{}: the glTF maps differ in size",
                                 roughnessPng.string(), rough.width, rough.height,
                                 anisotropyPng.string(), aniso.width, aniso.height));
  auto factor = [&](const char* key, double fallback) {
    const auto it = aniso.attributes.find(key);
    if (it == aniso.attributes.end()) return fallback;
    try {
      return std::stod(it->second);
    } catch (const std::exception&) {
      throw InputError(
          fmt::format("{}: {} = \"{}\" is not a number", anisotropyPng.string(), key, it->second));
    }
  };
  const double rotation = factor("mdfbake:anisotropyRotation", 0);
  const double strength = factor("mdfbake:anisotropyStrength", 1);
  render::FloatImage m;
  m.width = rough.width;
  m.height = rough.height;
  m.channels = 4;
  m.pixels.resize(size_t(m.width) * size_t(m.height) * 4);
  for (size_t t = 0; t < size_t(m.width) * size_t(m.height); ++t) {
    const float* r = &rough.pixels[t * size_t(rough.channels)];
    const float* a = &aniso.pixels[t * size_t(aniso.channels)];
    const double angle = std::atan2(2.0 * a[1] - 1, 2.0 * a[0] - 1) + rotation;
    m.pixels[4 * t] = r[1];
    m.pixels[4 * t + 1] = float(strength * a[2]);
    m.pixels[4 * t + 2] = float(std::cos(angle));
    m.pixels[4 * t + 3] = float(std::sin(angle));
  }
  // The engine fit's choice (MATH.md section 17.4): a file without the extension.
  const auto fit = aniso.attributes.find("mdfbake:fit");
  if (fit != aniso.attributes.end()) m.attributes["mdfbake:fit"] = fit->second;
  return m;
}

std::vector<Technique> techniquesOf(const PreviewRequest& rq) {
  std::vector<Technique> out;
  for (const std::string& n : previewTechniques(rq)) out.push_back(*render::parseTechnique(n));
  return out;
}

std::string shadingName(Technique t, mdf::Filter f) {
  return std::string(render::techniqueName(t)) +
         (f == mdf::Filter::None ? std::string() : fmt::format(" ({})", mdf::filterName(f)));
}

fs::path besideSheet(const fs::path& sheet, const std::string& suffix, const std::string& ext) {
  return sheet.parent_path() / (sheet.stem().string() + "_" + suffix + ext);
}

std::string imageSuffix(Technique t, mdf::Filter f, size_t variation, size_t variations) {
  return std::string(render::techniqueName(t)) +
         (f == mdf::Filter::None ? "" : "_" + std::string(mdf::filterName(f))) +
         (variations > 1 ? fmt::format("_{}", char('a' + variation)) : "");
}

bool timed(const PreviewRequest& rq) {
  return (!rq.costTable.empty() || rq.timing) && rq.params.frames > 0;
}

struct TimingRow {
  Technique technique;
  mdf::Filter filter;
  double seconds;              // per frame, median of the rounds
  double cost = 0;             // median over the rounds of the time relative to Gouraud's
  std::vector<double> rounds;  // seconds per frame in each round, in round order
};

// Round-robin over the techniques in short rounds (two frames each where the frame count
// allows), so that drift of the machine (other jobs, clocks) falls on every technique
// alike; per technique the median of its rounds, and its cost as the median of its ratio
// to the baseline (the first technique) within each round, which a slow phase changes far
// less than either time.
std::vector<TimingRow> measure(render::PreviewRenderer& r, const std::vector<Technique>& techniques,
                               const std::vector<mdf::Filter>& filters, int frames, int warmup,
                               Progress& progress) {
  const int rounds = std::clamp(frames / 2, 1, 64);
  const int perRound = std::max(1, frames / rounds);
  // The warm-up frames go through the timer, so that its first use is warm too; the
  // image pass has already compiled and drawn every technique once.
  for (size_t k = 0; k < techniques.size(); ++k)
    for (int w = 0; w < warmup; ++w)
      (void)r.secondsPerFrame(techniques[k], 1, render::PreviewRenderer::FrameTimer::CpuClock,
                              filters[k]);
  std::vector<std::vector<double>> samples(techniques.size());
  for (int round = 0; round < rounds; ++round)
    for (size_t k = 0; k < techniques.size(); ++k) {
      samples[k].push_back(r.secondsPerFrame(
          techniques[k], perRound, render::PreviewRenderer::FrameTimer::CpuClock, filters[k]));
      advance(progress,
              double(round * techniques.size() + k + 1) / double(rounds * techniques.size()));
    }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  std::vector<TimingRow> out;
  for (size_t k = 0; k < techniques.size(); ++k) {
    std::vector<double> ratio;
    for (int round = 0; round < rounds; ++round)
      ratio.push_back(samples[k][size_t(round)] / samples[0][size_t(round)]);
    out.push_back({techniques[k], filters[k], median(samples[k]), median(ratio), samples[k]});
  }
  return out;
}

}  // namespace

std::vector<std::string> previewTechniques(const PreviewRequest& rq) {
  std::vector<std::string> names =
      rq.params.techniques.empty() ? rq.scene.techniques : techniqueList(rq.params.techniques);
  std::vector<std::string> out;
  if (names.empty() || (names.size() == 1 && names[0] == "all")) {
    for (Technique t : render::kAllTechniques) out.emplace_back(render::techniqueName(t));
    return out;
  }
  for (const std::string& n : names) {
    if (!render::parseTechnique(n))
      throw InputError(fmt::format("techniques: unknown technique '{}'", n));
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  return out;
}

std::vector<mdf::Filter> previewFilters(const PreviewRequest& rq) {
  const std::vector<std::string> techniques = previewTechniques(rq);
  const std::vector<std::string> names =
      rq.params.filter.empty() ? rq.scene.filters : techniqueList(rq.params.filter);
  if (names.size() > 1 && names.size() != techniques.size())
    throw InputError(
        fmt::format("filter: {} filters for {} techniques: give one for all, or one per technique",
                    names.size(), techniques.size()));
  std::vector<mdf::Filter> out;
  for (size_t k = 0; k < techniques.size(); ++k) {
    const std::string& n = names.empty() ? std::string("none") : names[names.size() > 1 ? k : 0];
    const auto f = mdf::parseFilter(n);
    if (!f) throw InputError(fmt::format("filter: unknown filter '{}' (known: none, moments)", n));
    const Technique t = *render::parseTechnique(techniques[k]);
    // One filter for all applies moments where there is a filtered form.
    if (*f == mdf::Filter::Moments && !render::techniqueHasFilteredForm(t)) {
      if (names.size() > 1)
        throw InputError(fmt::format(
            "filter: technique {} has no filtered form (nmap, frame, mdf, mdf-jacobian, mobius "
            "and gltf-aniso have one, MATH.md section 16)",
            techniques[k]));
      out.push_back(mdf::Filter::None);
      continue;
    }
    out.push_back(*f);
  }
  return out;
}

std::vector<fs::path> outputsOf(const PreviewRequest& rq) {
  const Scene s = drawnScene(rq);
  const std::vector<Technique> techniques = techniquesOf(rq);
  const std::vector<mdf::Filter> filters = previewFilters(rq);
  const size_t variations = variationsOf(s).size();
  std::vector<fs::path> out = {rq.sheet};
  for (size_t vi = 0; vi < variations; ++vi)
    for (size_t k = 0; k < techniques.size(); ++k) {
      const std::string suffix = imageSuffix(techniques[k], filters[k], vi, variations);
      out.push_back(besideSheet(rq.sheet, suffix, ".exr"));
      out.push_back(besideSheet(rq.sheet, suffix, ".png"));
    }
  if (!rq.costTable.empty()) out.push_back(rq.costTable);
  return out;
}

void validate(const PreviewRequest& rq) {
  const std::string ext = rq.sheet.extension().string();
  if (ext != ".png" && ext != ".exr" && ext != ".jpg" && ext != ".tif")
    throw InputError("-o " + rq.sheet.string() +
                     ": the contact sheet is written as .png, .exr, .jpg or .tif");
  if (!rq.costTable.empty() && rq.costTable.extension() != ".json")
    throw InputError("cost table " + rq.costTable.string() + ": written as JSON (.json)");
  if (!rq.costTable.empty() && rq.params.frames == 0)
    throw InputError("a cost table needs frames > 0 ([preview] frames, --frames)");
  if (rq.roughnessMap.empty() != rq.anisotropyMap.empty())
    throw InputError("gltf-aniso reads both glTF maps (roughness and anisotropy) or neither");
  if (!rq.roughnessMap.empty() &&
      (rq.roughnessMap.extension() != ".png" || rq.anisotropyMap.extension() != ".png"))
    throw InputError("the glTF maps gltf-aniso reads are PNG files (.png)");
  if (!render::parseGlBackend(rq.params.gl))
    throw InputError("gl " + rq.params.gl + ": one of osmesa, egl, auto");
  const Scene s = drawnScene(rq);
  const std::vector<std::string> names = previewTechniques(rq);
  const bool lutWarp = std::count(names.begin(), names.end(), "lut-warp") > 0;
  const auto variant = mdf::parseVariant(s.lut.variant);
  if (lutWarp &&
      (!variant || (*variant != mdf::Variant::Mdf && *variant != mdf::Variant::MdfJacobian)))
    throw InputError(
        "lut-warp shades mdf or mdf-jacobian: set lut.variant (or --lut-variant) to one of them");
  // A table file holds one material (its header, checked by bake::sceneLut when read):
  // variations of other lobes cannot share it.
  const std::vector<SceneVariation> variations = variationsOf(s);
  if (std::count(names.begin(), names.end(), "lut-mdf") > 0 && !s.lutMdfFile.empty())
    for (const SceneVariation& v : variations)
      if (v.ex != variations[0].ex || v.ey != variations[0].ey)
        throw InputError(fmt::format(
            "{}: lut-mdf reads the one table {}, but the [[variation]] tables ask for other "
            "lobes: bake the tables in place (no lut.mdf_file / outputs.lut) or drop lut-mdf",
            s.name, s.lutMdfFile.string()));
  std::set<fs::path> seen;
  for (const fs::path& p : outputsOf(rq)) {
    if (!seen.insert(p.lexically_normal()).second)
      throw InputError(
          fmt::format("{}: written twice (two outputs of the preview share a name)", p.string()));
    checkOutputPath(p == rq.sheet ? "-o" : "output", p);
  }
  checkMemory(fmt::format("size {}", s.size), double(s.size) * s.size * 4 * 4 * 6.0);
  // The tables baked in place (scene::ResolvedLut::bytes) and their GL textures.
  double lutBytes = 0;
  for (const auto& [name, content, file] : {std::tuple{"lut-mdf", "mdf", s.lutMdfFile},
                                            std::tuple{"lut-warp", "warp", s.lutWarpFile}}) {
    if (!file.empty() || std::count(names.begin(), names.end(), name) == 0) continue;
    scene::LutParams p = s.lut;
    p.content = content;
    lutBytes += 2 * scene::resolveLut(p).bytes;
  }
  checkMemory(fmt::format("lut.delta_res x lut.h_res = {}x{}", s.lut.deltaRes, s.lut.hRes),
              lutBytes);
}

// The stretch of geometry.mesh's UVs (MATH.md section 14): a line for the user, a warning
// where pits would be distorted by more than kUvAnisotropyWarning, and the figures
// in the summary (--json, the bake's manifest).
static void noteUvStretch(const Scene& scene, const SceneAssets& assets, Progress& progress,
                          nlohmann::json& summary) {
  const render::UvStretch& u = *assets.uvStretch;
  const std::string source = assets.generatedUvCharts
                                 ? fmt::format("made in {} LSCM chart(s)", assets.generatedUvCharts)
                                 : std::string("the file's");
  progress.note(fmt::format(
      "{}: UVs {}: stretch sigma in [{:.3g}, {:.3g}], anisotropy sigma_max/sigma_min "
      "{:.3g} median, {:.3g} at 90 %, {:.3g} at 99 % of the area, worst {:.3g}; "
      "map repeat {:.4g} x {:.4g}",
      scene.meshFile.filename().string(), source, u.sigmaMin, u.sigmaMax, u.anisotropyP50,
      u.anisotropyP90, u.anisotropyP99, u.anisotropyMax, assets.tilingU, assets.tilingV));
  std::string warning;
  if (u.trianglesAboveThreshold) {
    warning = fmt::format(
        "warning: {}: {} triangle(s), {:.3g} % of the surface, stretch the UVs "
        "anisotropically by more than {:g} (sigma_max/sigma_min): pits there are "
        "drawn as ellipses up to {:.3g} times longer than wide",
        scene.meshFile.filename().string(), u.trianglesAboveThreshold, 100 * u.areaAboveThreshold,
        u.threshold, u.anisotropyMax);
    progress.note(warning);
  }
  const auto finite = [](double x) {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
  };
  summary["uv_stretch"] = {{"mesh", scene.meshFile.filename().string()},
                           {"generated_charts", assets.generatedUvCharts},
                           {"sigma_min", u.sigmaMin},
                           {"sigma_max", u.sigmaMax},
                           {"anisotropy_p50", finite(u.anisotropyP50)},
                           {"anisotropy_p90", finite(u.anisotropyP90)},
                           {"anisotropy_p99", finite(u.anisotropyP99)},
                           {"anisotropy_max", finite(u.anisotropyMax)},
                           {"warning_threshold", u.threshold},
                           {"area_above_threshold", u.areaAboveThreshold},
                           {"triangles_above_threshold", u.trianglesAboveThreshold},
                           {"flipped_triangles", u.flippedTriangles},
                           {"tiling", {assets.tilingU, assets.tilingV}}};
  if (!warning.empty()) summary["uv_stretch"]["warning"] = warning;
}

StageResult runPreview(const PreviewRequest& rq, Progress& progress) {
  validate(rq);
  const Scene scene = drawnScene(rq);
  const std::vector<Technique> techniques = techniquesOf(rq);
  const std::vector<mdf::Filter> filters = previewFilters(rq);
  const auto backend = render::parseGlBackend(rq.params.gl);
  StageResult result;
  if (!scene.normalMapFile.empty()) result.read.push_back(scene.normalMapFile);
  if (!scene.environmentFile.empty()) result.read.push_back(scene.environmentFile);

  progress.step("drawing");
  const auto t0 = std::chrono::steady_clock::now();
  const bool filtered = std::count(filters.begin(), filters.end(), mdf::Filter::Moments) > 0;
  // The filtered forms read the surface's sub-texel moments (MATH.md 16).
  const SceneAssets assets = loadSceneAssets(scene, {true, false, filtered}, rq.surface.get());
  if (assets.uvStretch) noteUvStretch(scene, assets, progress, result.summary);
  render::PreviewSetup setup = makePreviewSetup(scene, assets);
  setup.filtered = filtered;
  const std::vector<SceneVariation> variations = variationsOf(scene);
  const bool wantLutMdf = std::count(techniques.begin(), techniques.end(), Technique::LutMdf) > 0;
  const bool wantLutWarp = std::count(techniques.begin(), techniques.end(), Technique::LutWarp) > 0;
  mdf::LutImage lutMdf, lutWarp;
  if (wantLutMdf) {
    lutMdf = sceneLut(scene, mdf::LutContent::Mdf, variations[0].ex, variations[0].ey);
    setup.lutMdf = &lutMdf;
    if (!scene.lutMdfFile.empty()) result.read.push_back(scene.lutMdfFile);
  }
  // gltf-aniso from the exported maps, where the bake made them; they hold the scene's
  // own lobe, so only where no [[variation]] changes it.
  render::FloatImage gltfMap;
  const bool wantGltfAniso =
      std::count(techniques.begin(), techniques.end(), Technique::GltfAniso) > 0;
  if (wantGltfAniso && !rq.roughnessMap.empty()) {
    bool ownLobe = true;
    for (const SceneVariation& v : variations) ownLobe &= v.ex == scene.ex && v.ey == scene.ey;
    if (ownLobe) {
      gltfMap = gltfMapOf(rq.roughnessMap, rq.anisotropyMap);
      setup.gltfMap = &gltfMap;
      setup.gltfCore = gltfMap.attributes.count("mdfbake:fit") &&
                       gltfMap.attributes.at("mdfbake:fit") == "isotropic";
      result.read.push_back(rq.roughnessMap);
      result.read.push_back(rq.anisotropyMap);
    } else {
      progress.note(
          "gltf-aniso: the [[variation]] tables change the lobe, so it shades their exponents, "
          "not the exported maps (which hold the scene's own lobe)");
    }
  }
  result.summary["gltfMaps"] = setup.gltfMap != nullptr;
  if (wantLutWarp) {
    lutWarp = sceneLut(scene, mdf::LutContent::Warp, 0, 0);
    setup.lutWarp = &lutWarp;
    if (!scene.lutWarpFile.empty()) result.read.push_back(scene.lutWarpFile);
  }

  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createGlContext(*backend);
  } catch (const render::GlContextError& e) {
    throw std::runtime_error(e.what());
  }
  render::PreviewRenderer renderer(*context, setup);
  for (size_t k = 0; k < techniques.size(); ++k) renderer.prepare(techniques[k], filters[k]);
  progress.note(context->description());

  // Every file of the preview (images, sheet, cost table) goes into place together at the
  // end, after the timing: a failure or an interrupt leaves the previous set whole.
  render::OutputSet set;
  nlohmann::json images = nlohmann::json::array();
  std::vector<render::FloatImage> display;
  std::vector<std::string> labels;
  const size_t total = variations.size() * techniques.size();
  for (size_t vi = 0; vi < variations.size(); ++vi) {
    const SceneVariation& v = variations[vi];
    renderer.setLobe(float(v.ex), float(v.ey));
    if (wantLutMdf && vi > 0) {
      lutMdf = sceneLut(scene, mdf::LutContent::Mdf, v.ex, v.ey);
      renderer.setLutMdf(&lutMdf);
    }
    for (size_t k = 0; k < techniques.size(); ++k) {
      const Technique t = techniques[k];
      const mdf::Filter f = filters[k];
      renderer.render(t, f);
      render::FloatImage linear = renderer.readColor();
      const std::string suffix = imageSuffix(t, f, vi, variations.size());
      linear.attributes = {{"mdfbake:technique", std::string(render::techniqueName(t))},
                           {"mdfbake:filter", std::string(mdf::filterName(f))},
                           {"mdfbake:scene", sceneLabel(scene)},
                           {"mdfbake:ex", num(v.ex)},
                           {"mdfbake:ey", num(v.ey)},
                           {"mdfbake:gl", context->description()},
                           {"mdfbake:version", MDFBAKE_VERSION}};
      const fs::path exr = besideSheet(rq.sheet, suffix, ".exr"),
                     png = besideSheet(rq.sheet, suffix, ".png");
      render::writeImage(set, exr, linear);
      render::FloatImage srgb = render::toneMapToSrgb(linear, float(scene.exposure));
      render::writeImage(set, png, srgb, {render::PixelType::UInt8, "zip"});
      display.push_back(std::move(srgb));
      labels.push_back(v.label.empty() ? shadingName(t, f)
                                       : fmt::format("{} {}", shadingName(t, f), v.label));
      images.push_back({{"technique", render::techniqueName(t)},
                        {"filter", mdf::filterName(f)},
                        {"variation", v.label},
                        {"exr", exr.string()},
                        {"png", png.string()}});
      result.wrote.push_back(exr);
      result.wrote.push_back(png);
      advance(progress, double(images.size()) / double(total));
    }
  }
  // The sheet holds the images and their labels only: no timing reaches it.
  std::vector<render::ContactSheetCell> cells;
  for (size_t k = 0; k < display.size(); ++k) cells.push_back({&display[k], labels[k]});
  std::string warning;
  const render::FloatImage sheet = render::makeContactSheet(
      cells,
      techniques.size() == 1 || variations.size() == 1 ? render::autoColumns()
                                                       : int(techniques.size()),
      scene.title, render::defaultFontPath(), &warning);
  if (!warning.empty()) progress.note(warning);
  render::writeImage(
      set, rq.sheet, sheet,
      {rq.sheet.extension() == ".exr" ? render::PixelType::Float : render::PixelType::UInt8,
       "zip"});
  result.wrote.insert(result.wrote.begin(), rq.sheet);
  const double imageSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Timing, after every image is written and flushed: Gouraud is always measured, as the
  // baseline.
  nlohmann::json timing = nlohmann::json::array();
  if (timed(rq)) {
    set.close();
    progress.step("timing");
    renderer.setLobe(float(variations[0].ex), float(variations[0].ey));
    std::vector<Technique> list = techniques;
    std::vector<mdf::Filter> listFilters = filters;
    if (std::find(list.begin(), list.end(), Technique::Gouraud) == list.end()) {
      list.insert(list.begin(), Technique::Gouraud);
      listFilters.insert(listFilters.begin(), mdf::Filter::None);
    }
    for (size_t k = 0; k < list.size(); ++k) renderer.prepare(list[k], listFilters[k]);
    for (const TimingRow& r :
         measure(renderer, list, listFilters, rq.params.frames, rq.params.warmup, progress)) {
      nlohmann::json rounds = nlohmann::json::array();
      for (double s : r.rounds) rounds.push_back(1e3 * s);
      timing.push_back({{"technique", render::techniqueName(r.technique)},
                        {"filter", mdf::filterName(r.filter)},
                        {"msPerFrame", 1e3 * r.seconds},
                        {"fps", 1 / r.seconds},
                        {"cost", r.cost},
                        {"roundsMs", rounds}});
    }
  }

  nlohmann::json& s = result.summary;
  s["scene"] = scene.name;
  s["gl"] = context->description();
  s["size"] = scene.size;
  s["frames"] = timed(rq) ? rq.params.frames : 0;
  s["warmup"] = rq.params.warmup;
  s["contactSheet"] = rq.sheet.string();
  s["imageSeconds"] = imageSeconds;
  s["images"] = images;
  s["timing"] = timing;
  if (!rq.costTable.empty()) {
    // The file holds the timing and what it was measured on, no paths (it is the same
    // wherever the outputs are).
    const nlohmann::json cost = {{"scene", sceneLabel(scene)}, {"gl", s["gl"]},
                                 {"size", scene.size},         {"frames", s["frames"]},
                                 {"warmup", rq.params.warmup}, {"timing", timing}};
    set.addText(rq.costTable, cost.dump(2) + "\n");
    result.wrote.push_back(rq.costTable);
  }
  commitOutputs(set);
  return result;
}

}  // namespace bake
