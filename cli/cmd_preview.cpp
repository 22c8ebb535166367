// mdfbake preview: the scene rendered headless with OpenGL 4.5 core (OSMesa or EGL) by
// every chosen technique (MATH.md section 3, Gouraud and the LUT techniques): per
// technique a linear EXR and a tone-mapped sRGB PNG, a labelled contact sheet, and the
// cost table of Kang 2010, figure 14 (time per frame relative to Gouraud, and fps).
#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "common.h"
#include "mdf/lut.h"
#include "mdf/metals.h"
#include "preview_setup.h"
#include "render/atomic_file.h"
#include "render/contact_sheet.h"
#include "render/gl_context.h"
#include "render/image_io.h"
#include "render/preview_renderer.h"
#include "scene.h"

namespace cli {

namespace {

struct PreviewOptions {
  CommonOptions common;
  std::string sceneFile;
  std::string sceneName;
  std::string gl = "auto";
  int size = 0;
  std::string techniques;
  int frames = 60;
  int warmup = 5;
  bool printScene = false;
  // Scene overrides (applied when given).
  std::optional<double> ex, ey, brushing, exposure, envIntensity;
  std::string metal, f0, shape, normalMap, normalConvention, tiling, env, lutVariant, lutRes;
  std::string lutMdfFile, lutWarpFile;
};

using render::Technique;

std::vector<Technique> parseTechniques(const std::string& list, const Scene& scene) {
  std::vector<std::string> names;
  if (!list.empty()) {
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) names.push_back(item);
  } else {
    names = scene.techniques;
  }
  std::vector<Technique> out;
  if (names.empty() || (names.size() == 1 && names[0] == "all")) {
    out.assign(render::kAllTechniques.begin(), render::kAllTechniques.end());
    return out;
  }
  for (const std::string& n : names) {
    const auto t = render::parseTechnique(n);
    if (!t) {
      std::string known;
      for (Technique k : render::kAllTechniques) {
        if (!known.empty()) known += ',';
        known += render::techniqueName(k);  // appended: "literal" + string warns (-Wrestrict)
      }
      throw UsageError(fmt::format("--techniques {}: unknown technique '{}' (known: {}, or all)",
                                   list, n, known));
    }
    if (std::find(out.begin(), out.end(), *t) == out.end()) out.push_back(*t);
  }
  return out;
}

void applyOverrides(const PreviewOptions& o, Scene& s) {
  if (o.size) s.size = o.size;
  if (o.ex) s.ex = *o.ex;
  if (o.ey) s.ey = *o.ey;
  if (o.ex || o.ey) s.variations.clear();  // the flags name one material
  if (o.brushing) s.brushingDeg = *o.brushing;
  if (o.exposure) s.exposure = *o.exposure;
  if (!o.metal.empty()) {
    s.metal = o.metal;
    s.f0.reset();
  }
  if (!o.f0.empty()) {
    MaterialOptions m;
    m.f0 = o.f0;
    s.f0 = m.parsedF0();
  }
  if (!o.shape.empty()) s.shape = o.shape;
  if (!o.normalMap.empty()) {
    if (o.normalMap == "none") {
      s.normalMapFile.clear();
      s.pits.reset();
    } else {
      s.normalMapFile = o.normalMap;
      s.pits.reset();
    }
  }
  if (!o.normalConvention.empty()) s.normalMapDirectX = o.normalConvention == "directx";
  if (!o.tiling.empty()) {
    double u = 0, v = 0;
    char comma = 0;
    std::istringstream in(o.tiling);
    if (!(in >> u)) throw UsageError("--tiling " + o.tiling + ": give U or U,V (positive numbers)");
    v = u;
    if (in >> comma && (comma != ',' || !(in >> v)))
      throw UsageError("--tiling " + o.tiling + ": give U or U,V (positive numbers)");
    if (!(u > 0 && v > 0 && u <= 1e4 && v <= 1e4))
      throw UsageError("--tiling " + o.tiling + ": must be in (0, 1e4]");
    s.tilingU = u;
    s.tilingV = v;
  }
  if (!o.env.empty()) {
    s.environmentFile.clear();
    s.environmentProcedural.clear();
    if (o.env == "studio")
      s.environmentProcedural = "studio";
    else if (o.env != "none")
      s.environmentFile = o.env;
  }
  if (o.envIntensity) s.environmentIntensity = *o.envIntensity;
  if (!o.lutVariant.empty()) s.lut.variant = o.lutVariant;
  if (!o.lutRes.empty()) {
    int m = 0, n = 0;
    char x = 0;
    std::istringstream in(o.lutRes);
    if (!(in >> m >> x >> n) || x != 'x' || m < 1 || m > 512 || n < 2 || n > 1024)
      throw UsageError("--lut-res " + o.lutRes +
                       ": give MxN with 1 <= M <= 512 and 2 <= N <= 1024");
    s.lut.deltaRes = m;
    s.lut.hRes = n;
  }
  if (!o.lutMdfFile.empty()) s.lutMdfFile = o.lutMdfFile;
  if (!o.lutWarpFile.empty()) s.lutWarpFile = o.lutWarpFile;
}

std::filesystem::path besideOutput(const std::filesystem::path& sheet, const std::string& suffix,
                                   const std::string& ext) {
  return sheet.parent_path() / (sheet.stem().string() + "_" + suffix + ext);
}

struct TimingRow {
  Technique technique;
  double seconds;              // per frame, median of the rounds
  double cost = 0;             // median over the rounds of the time relative to Gouraud's
  std::vector<double> rounds;  // seconds per frame in each round, in round order
};

// Round-robin over the techniques in short rounds (two frames each where the frame count
// allows), so that drift of the machine (other jobs, clocks; on a shared machine it comes
// in phases of a few seconds) falls on every technique alike; per technique the median of
// its rounds, and its cost as the median of its ratio to the baseline (the first
// technique) within each round, which a slow phase changes far less than either time.
// Long rounds (10 frames, at most 7) let one phase decide a technique's median: mdf /
// nmap at 1024² came out between 1.04 and 1.36 in runs a minute apart.
std::vector<TimingRow> measure(render::PreviewRenderer& r, const std::vector<Technique>& techniques,
                               int frames, int warmup, bool quiet) {
  const int rounds = std::clamp(frames / 2, 1, 64);
  const int perRound = std::max(1, frames / rounds);
  for (Technique t : techniques) {
    for (int k = 0; k < warmup; ++k) r.render(t);
    (void)r.secondsPerFrame(t, 1);
  }
  std::vector<std::vector<double>> samples(techniques.size());
  Progress progress("preview timing", quiet);
  for (int round = 0; round < rounds; ++round) {
    for (size_t k = 0; k < techniques.size(); ++k) {
      samples[k].push_back(r.secondsPerFrame(techniques[k], perRound));
      if (!progress.update(double(round * techniques.size() + k + 1) /
                           double(rounds * techniques.size())))
        throw std::runtime_error("interrupted");
    }
  }
  progress.finish();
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
    out.push_back({techniques[k], median(samples[k]), median(ratio), samples[k]});
  }
  return out;
}

int runPreview(const PreviewOptions& o) {
  if (!o.sceneFile.empty() && !o.sceneName.empty())
    throw UsageError(
        fmt::format("give a scene file ({}) or --scene {}, not both", o.sceneFile, o.sceneName));
  if (o.printScene) {
    std::cout << builtinSceneText(o.sceneName.empty() ? "default" : o.sceneName);
    return kExitOk;
  }
  Scene scene = o.sceneFile.empty() ? builtinScene(o.sceneName.empty() ? "default" : o.sceneName)
                                    : loadScene(o.sceneFile);
  applyOverrides(o, scene);
  const std::vector<Technique> techniques = parseTechniques(o.techniques, scene);
  const auto backend = render::parseGlBackend(o.gl);
  if (!backend) throw UsageError("--gl " + o.gl + ": one of osmesa, egl, auto");
  const std::filesystem::path sheetPath = o.common.output.empty() ? "preview.png" : o.common.output;
  const std::string ext = sheetPath.extension().string();
  if (ext != ".png" && ext != ".exr" && ext != ".jpg" && ext != ".tif")
    throw UsageError("-o " + sheetPath.string() +
                     ": the contact sheet is written as .png, .exr, .jpg or .tif");
  checkOutputPath("-o", sheetPath);
  checkMemory(fmt::format("--size {}", scene.size), double(scene.size) * scene.size * 4 * 4 * 6.0);

  const auto t0 = std::chrono::steady_clock::now();
  const SceneAssets assets = loadSceneAssets(scene);
  render::PreviewSetup setup = makePreviewSetup(scene, assets);
  std::vector<SceneVariation> variations = scene.variations;
  if (variations.empty()) variations.push_back({"", scene.ex, scene.ey});
  const bool wantLutMdf = std::count(techniques.begin(), techniques.end(), Technique::LutMdf) > 0;
  const bool wantLutWarp = std::count(techniques.begin(), techniques.end(), Technique::LutWarp) > 0;
  mdf::LutImage lutMdf, lutWarp;
  if (wantLutMdf) {
    lutMdf = sceneLut(scene, mdf::LutContent::Mdf, variations[0].ex, variations[0].ey);
    setup.lutMdf = &lutMdf;
  }
  if (wantLutWarp) {
    if (setup.lutVariant != mdf::Variant::Mdf && setup.lutVariant != mdf::Variant::MdfJacobian)
      throw UsageError(
          "lut-warp shades mdf or mdf-jacobian: set lut.variant (or --lut-variant) to one of them");
    lutWarp = sceneLut(scene, mdf::LutContent::Warp, 0, 0);
    setup.lutWarp = &lutWarp;
  }

  std::unique_ptr<render::GlContext> context;
  try {
    context = render::createGlContext(*backend);
  } catch (const render::GlContextError& e) {
    throw std::runtime_error(e.what());
  }
  render::PreviewRenderer renderer(*context, setup);
  for (Technique t : techniques) renderer.prepare(t);
  if (!o.common.quiet && !o.common.json)
    std::fprintf(stderr, "mdfbake preview: %s\n", context->description().c_str());

  // Images.
  struct Output {
    Technique technique;
    std::string variation;
    std::filesystem::path exr, png;
  };
  std::vector<Output> outputs;
  std::vector<render::FloatImage> display;
  std::vector<std::string> labels;
  for (size_t vi = 0; vi < variations.size(); ++vi) {
    const SceneVariation& v = variations[vi];
    renderer.setLobe(float(v.ex), float(v.ey));
    if (wantLutMdf && vi > 0) {
      lutMdf = sceneLut(scene, mdf::LutContent::Mdf, v.ex, v.ey);
      renderer.setLutMdf(&lutMdf);
    }
    for (Technique t : techniques) {
      renderer.render(t);
      render::FloatImage linear = renderer.readColor();
      const std::string suffix = std::string(render::techniqueName(t)) +
                                 (variations.size() > 1 ? fmt::format("_{}", char('a' + vi)) : "");
      linear.attributes = {{"mdfbake:technique", std::string(render::techniqueName(t))},
                           {"mdfbake:scene", scene.name},
                           {"mdfbake:ex", formatNumber(v.ex)},
                           {"mdfbake:ey", formatNumber(v.ey)},
                           {"mdfbake:gl", context->description()},
                           {"mdfbake:version", MDFBAKE_VERSION}};
      Output out{t, v.label, besideOutput(sheetPath, suffix, ".exr"),
                 besideOutput(sheetPath, suffix, ".png")};
      render::writeImage(out.exr, linear);
      render::FloatImage srgb = render::toneMapToSrgb(linear, float(scene.exposure));
      render::writeImage(out.png, srgb, {render::PixelType::UInt8, "zip"});
      display.push_back(std::move(srgb));
      labels.push_back(v.label.empty() ? std::string(render::techniqueName(t))
                                       : fmt::format("{} {}", render::techniqueName(t), v.label));
      outputs.push_back(std::move(out));
    }
  }
  std::vector<render::ContactSheetCell> cells;
  for (size_t k = 0; k < display.size(); ++k) cells.push_back({&display[k], labels[k]});
  std::string warning;
  render::FloatImage sheet = render::makeContactSheet(
      cells, int(techniques.size() == 1 ? variations.size() : techniques.size()), scene.title,
      render::defaultFontPath(), &warning);
  if (!warning.empty() && !o.common.quiet)
    std::fprintf(stderr, "mdfbake preview: %s\n", warning.c_str());
  render::writeImage(sheetPath, sheet,
                     {ext == ".exr" ? render::PixelType::Float : render::PixelType::UInt8, "zip"});
  const double imageSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Timing: Gouraud is always measured, as the baseline of the cost.
  std::vector<TimingRow> timing;
  if (o.frames > 0) {
    renderer.setLobe(float(variations[0].ex), float(variations[0].ey));
    std::vector<Technique> timed = techniques;
    if (std::find(timed.begin(), timed.end(), Technique::Gouraud) == timed.end())
      timed.insert(timed.begin(), Technique::Gouraud);
    for (Technique t : timed) renderer.prepare(t);
    timing = measure(renderer, timed, o.frames, o.warmup, o.common.quiet || o.common.json);
  }

  if (o.common.json) {
    std::string s = fmt::format(
        "{{\"command\":\"preview\",\"scene\":{},\"gl\":{},\"size\":{},\"frames\":{},"
        "\"contactSheet\":{},\"imageSeconds\":{:.3f},\"images\":[",
        jsonString(scene.name), jsonString(context->description()), scene.size, o.frames,
        jsonString(sheetPath.string()), imageSeconds);
    for (size_t k = 0; k < outputs.size(); ++k)
      s += fmt::format("{}{{\"technique\":\"{}\",\"variation\":{},\"exr\":{},\"png\":{}}}",
                       k ? "," : "", render::techniqueName(outputs[k].technique),
                       jsonString(outputs[k].variation), jsonString(outputs[k].exr.string()),
                       jsonString(outputs[k].png.string()));
    s += "],\"timing\":[";
    for (size_t k = 0; k < timing.size(); ++k) {
      std::string rounds;
      for (size_t j = 0; j < timing[k].rounds.size(); ++j)
        rounds += fmt::format("{}{:.4f}", j ? "," : "", 1e3 * timing[k].rounds[j]);
      s += fmt::format(
          "{}{{\"technique\":\"{}\",\"msPerFrame\":{:.4f},\"fps\":{:.2f},\"cost\":{:.4f},"
          "\"roundsMs\":[{}]}}",
          k ? "," : "", render::techniqueName(timing[k].technique), 1e3 * timing[k].seconds,
          1 / timing[k].seconds, timing[k].cost, rounds);
    }
    std::cout << s << "]}\n";
    return kExitOk;
  }
  if (!o.common.quiet)
    std::fprintf(stderr, "mdfbake preview: wrote %s and %zu EXR + PNG pairs beside it (%.2f s)\n",
                 sheetPath.c_str(), outputs.size(), imageSeconds);
  if (!timing.empty()) {
    std::string head = fmt::format("{:<10}", "Tech"), cost = fmt::format("{:<10}", "Cost"),
                fps = fmt::format("{:<10}", "FPS"), ms = fmt::format("{:<10}", "ms/frame");
    for (const TimingRow& r : timing) {
      const int w = std::max<int>(9, int(render::techniqueName(r.technique).size()) + 2);
      head += fmt::format("{:>{}}", render::techniqueName(r.technique), w);
      cost += fmt::format("{:>{}.3f}", r.cost, w);
      fps += fmt::format("{:>{}.1f}", 1 / r.seconds, w);
      ms += fmt::format("{:>{}.3f}", 1e3 * r.seconds, w);
    }
    std::cout << fmt::format(
        "Cost relative to Gouraud at {}x{}, {} frames each after {} of warm-up ({}):\n", scene.size,
        scene.size, o.frames, o.warmup, context->description());
    std::cout << head << "\n" << cost << "\n" << fps << "\n" << ms << "\n";
  }
  return kExitOk;
}

}  // namespace

Command registerPreview(CLI::App& root) {
  auto o = std::make_shared<PreviewOptions>();
  CLI::App* cmd = root.add_subcommand(
      "preview",
      "Render a scene headless with OpenGL 4.5 core (OSMesa or EGL) by each technique: "
      "per-technique EXR and "
      "PNG, a labelled contact sheet and the cost table of Kang 2010, figure 14.");
  addCommonOptions(
      *cmd, o->common, kOutput | kQuiet | kJson,
      "the contact sheet (.png, .exr, .jpg, .tif; default preview.png); the per-technique "
      "images are written beside it as <stem>_<technique>.exr and .png");
  cmd->add_option("scene_file", o->sceneFile, "a scene file (TOML); see the man page for its keys");
  std::string names;
  for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option("--scene", o->sceneName, "a built-in scene: " + names + " (default: default)")
      ->check(CLI::IsMember(builtinSceneNames()));
  cmd->add_flag("--print-scene", o->printScene,
                "print the built-in scene's TOML (the default one, or --scene) and exit");
  cmd->add_option("--gl", o->gl, "the GL backend: osmesa, egl or auto (EGL first, then OSMesa)")
      ->check(CLI::IsMember({"auto", "osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_option("--size", o->size, "image side in pixels (default: the scene's)")
      ->check(CLI::Range(8, 8192));
  cmd->add_option(
      "--techniques", o->techniques,
      "comma list of gouraud,aniso,nmap,frame,mdf,mdf-jacobian,mobius,lut-mdf,lut-warp, or all "
      "(default: the scene's list, else all)");
  cmd->add_option("--frames", o->frames, "frames timed per technique (0: no timing)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--warmup", o->warmup, "untimed frames per technique before timing")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  auto number = [&](const char* name, std::optional<double>& target, const char* help, double lo,
                    double hi) {
    cmd->add_option_function<double>(
           name, [&target](double v) { target = v; }, help)
        ->check(finiteRange(lo, hi));
  };
  number("--ex", o->ex, "material.ex: exponent along the brushing direction", 0, 1e8);
  number("--ey", o->ey, "material.ey: exponent across it", 0, 1e8);
  number("--brushing", o->brushing,
         "material.brushing: angle of the brushing direction from +u, degrees", -360, 360);
  number("--exposure", o->exposure, "render.exposure: factor applied before tone mapping the PNGs",
         0, 1e6);
  number("--env-intensity", o->envIntensity, "environment.intensity", 0, 1e6);
  std::vector<std::string> metals;
  for (const auto& p : mdf::kMetalPresets) metals.emplace_back(p.name);
  cmd->add_option("--metal", o->metal, "material.metal: metal preset for F0")
      ->check(CLI::IsMember(metals));
  cmd->add_option("--f0", o->f0, "material.f0: linear RGB 'r,g,b' or one value in [0, 1]");
  cmd->add_option("--shape", o->shape, "geometry.shape: plane, sphere or torus")
      ->check(CLI::IsMember({"plane", "sphere", "torus"}));
  cmd->add_option("--normal-map", o->normalMap,
                  "normal_map.file: RGB = (n + 1)/2 tangent space (from mdfbake pits), or none");
  cmd->add_option("--normal-convention", o->normalConvention,
                  "normal_map.convention: opengl (green = +v) or directx")
      ->check(CLI::IsMember({"opengl", "directx"}));
  cmd->add_option("--tiling", o->tiling, "normal_map.tiling: repeats of the normal map, U or U,V");
  cmd->add_option("--env", o->env,
                  "environment.file: a lat-long EXR/HDR, studio (procedural) or none");
  std::vector<std::string> variants;
  for (mdf::Variant v : mdf::kAllVariants) variants.emplace_back(mdf::variantName(v));
  cmd->add_option("--lut-variant", o->lutVariant,
                  "lut.variant: the variant the lut techniques tabulate")
      ->check(CLI::IsMember(variants));
  cmd->add_option("--lut-res", o->lutRes,
                  "lut.delta_res x lut.h_res of the tables baked in place, MxN");
  cmd->add_option("--lut-mdf-file", o->lutMdfFile,
                  "lut.mdf_file: the lut-mdf table (from mdfbake lut) instead of baking it");
  cmd->add_option(
      "--lut-warp-file", o->lutWarpFile,
      "lut.warp_file: the lut-warp table (mdfbake lut --content warp) instead of baking it");
  return {cmd, [o] { return runPreview(*o); }};
}

}  // namespace cli
