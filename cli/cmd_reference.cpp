// mdfbake reference: the ray-traced ground truth (render/reference.h) of a plane scene
// (scene.h; the preview's camera, lights, material and environment, mapped onto the
// plane's frame by report/scene_reference.h): the real micro-geometry of the scene's
// libscratch pits traced with Embree, the undeformed Ashikhmin–Shirley BRDF in the frame
// of the analytic normal, direct light with shadow rays, the environment by importance
// sampling. Writes the radiance and the variance of each pixel's mean as EXR.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "commands.h"
#include "common.h"

#ifdef MDF_HAVE_EMBREE
#include "mdf/metals.h"
#include "render/image_io.h"
#include "render/reference.h"
#include "report/scene_reference.h"
#include "scene.h"
#endif

namespace cli {

#ifndef MDF_HAVE_EMBREE
// Built with -DMDF_WITH_EMBREE=OFF: the subcommand exists and says so.
Command registerReference(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("reference", "Ray-trace the ground truth (needs Embree: not built in)");
  cmd->allow_extras();
  return {cmd, [] () -> int {
            throw std::runtime_error("built without Embree: reconfigure with -DMDF_WITH_EMBREE=ON "
                                     "(Debian package libembree-dev)");
          }};
}
#else

namespace {

struct ReferenceOptions {
  CommonOptions common;
  std::string sceneFile, sceneName;
  std::filesystem::path variance;
  int size = 0;  // 0: the scene's render.size
  int spp = 64;
  int cells = 0;
  bool noShadows = false;
  // Overrides of the scene (applied when given).
  std::optional<double> ex, ey, radius, depth, envIntensity;
  std::optional<uint64_t> pits;
  std::string metal, f0, environment;
};

std::filesystem::path defaultVariancePath(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p.replace_extension();
  return p.string() + ".variance.exr";
}

void applyOverrides(const ReferenceOptions& o, Scene& s) {
  if (o.size) s.size = o.size;
  if (o.ex) s.ex = *o.ex;
  if (o.ey) s.ey = *o.ey;
  if (o.ex || o.ey) s.variations.clear();
  if (!o.metal.empty()) {
    s.metal = o.metal;
    s.f0.reset();
  }
  if (!o.f0.empty()) {
    MaterialOptions m;
    m.f0 = o.f0;
    s.f0 = m.parsedF0();
  }
  if (o.pits || o.radius || o.depth) {
    if (!s.pits) {
      if (!s.normalMapFile.empty())
        throw UsageError("--pits/--radius/--depth: the scene has a normal_map.file, not pits");
      s.pits = ScenePits{};
    }
    if (o.pits && *o.pits == 0)
      s.pits.reset();
    else {
      scene::PitsParams& p = s.pits->params;
      if (o.pits) p.count = int64_t(*o.pits);
      if (o.radius) p.radius = formatNumber(*o.radius);
      if (o.depth) p.depth = formatNumber(*o.depth);
      if (o.pits) s.pits->given.insert("count");
      if (o.radius) s.pits->given.insert("radius");
      if (o.depth) s.pits->given.insert("depth");
      try {
        scene::resolvePits(p, s.pits->given);
      } catch (const scene::ParamConflict& e) {
        throw UsageError(scene::pitsTable().flagMessage(scene::applyPreset(p, s.pits->given), e));
      }
    }
  }
  if (!o.environment.empty()) {
    s.environmentFile.clear();
    s.environmentProcedural.clear();
    if (o.environment == "studio") s.environmentProcedural = "studio";
    else if (o.environment != "none") {
      if (!std::filesystem::is_regular_file(o.environment))
        throw UsageError("--environment " + o.environment + ": no such file");
      s.environmentFile = o.environment;
    }
  }
  if (o.envIntensity) s.environmentIntensity = *o.envIntensity;
}

int runReference(const ReferenceOptions& o) {
  if (o.common.output.empty()) throw UsageError("-o/--output: give the EXR file to write");
  if (o.common.output.extension() != ".exr")
    throw UsageError("-o " + o.common.output.string() + ": the reference is written as OpenEXR (.exr)");
  const std::filesystem::path variancePath = o.variance.empty() ? defaultVariancePath(o.common.output) : o.variance;
  if (variancePath.extension() != ".exr")
    throw UsageError("--variance " + variancePath.string() + ": the variance is written as OpenEXR (.exr)");
  checkOutputPath("-o", o.common.output);
  checkOutputPath("--variance", variancePath);

  Scene scene = loadReferenceScene(o.sceneFile, o.sceneName);
  applyOverrides(o, scene);
  const SceneAssets assets = loadSceneAssets(scene);
  const TracedScene traced = referenceScene(scene, assets, {o.cells});
  const int cells = traced.scene.surface.cells();
  const double vertices = std::pow(double(cells) * traced.scene.surface.tilesX + 1, 2);
  // Vertices (12 bytes) plus Embree's grid BVH (measured: about 20 bytes a vertex more).
  checkMemory(fmt::format("--cells {}", cells), vertices * 40.0 + double(scene.size) * scene.size * 3 * 4 * 4);

  render::ReferenceSettings st;
  st.width = st.height = scene.size;
  st.spp = o.spp;
  st.seed = o.common.seed;
  st.shadows = !o.noShadows;
  Progress progress(fmt::format("reference {}x{} {} spp", scene.size, scene.size, o.spp), o.common.quiet);
  st.progress = [&](double f) { return progress.update(f); };
  ReferenceRun run = runReferenceRender(traced, st);
  progress.finish();
  render::ReferenceImage& image = run.image;
  if (image.cancelled || interrupted()) {
    std::fprintf(stderr, "mdfbake reference: interrupted; nothing written\n");
    return kExitInterrupted;
  }

  const auto attributes = referenceAttributes(scene, traced, run, o.spp, o.common.seed, !o.noShadows, "");
  image.radiance.attributes = attributes;
  image.variance.attributes = attributes;
  image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
  render::writeImage(o.common.output, image.radiance);
  render::writeImage(variancePath, image.variance);

  if (image.stats.nonFiniteSamples > 0)
    std::fprintf(stderr, "mdfbake reference: warning: %llu samples were not finite and counted as 0 (a bug)\n",
                 static_cast<unsigned long long>(image.stats.nonFiniteSamples));
  const double raysPerSecond = double(image.stats.rays()) / std::max(image.stats.seconds, 1e-9);
  if (o.common.json)
    std::cout << fmt::format(
        "{{\"command\":\"reference\",\"scene\":\"{}\",\"output\":\"{}\",\"variance\":\"{}\",\"width\":{},"
        "\"height\":{},\"spp\":{},\"seed\":{},\"cells\":{},\"embreeBytes\":{},\"buildSeconds\":{:.6f},"
        "\"renderSeconds\":{:.6f},\"rays\":{},\"raysPerSecond\":{:.0f}}}\n",
        scene.name, o.common.output.string(), variancePath.string(), scene.size, scene.size, o.spp, o.common.seed,
        cells, run.embreeBytes, run.buildSeconds, image.stats.seconds, image.stats.rays(), raysPerSecond);
  else if (!o.common.quiet)
    std::fprintf(stderr, "mdfbake reference: wrote %s and %s (%dx%d, %d spp, %.2f s, %.2f Mrays/s)\n",
                 o.common.output.c_str(), variancePath.c_str(), scene.size, scene.size, o.spp, image.stats.seconds,
                 raysPerSecond * 1e-6);
  return kExitOk;
}

}  // namespace

Command registerReference(CLI::App& root) {
  auto o = std::make_shared<ReferenceOptions>();
  CLI::App* cmd = root.add_subcommand(
      "reference",
      "Ray-trace the ground truth of a plane scene with Embree on the preview's camera: the real micro-geometry "
      "of the scene's pits, the Ashikhmin-Shirley BRDF in the frame of the analytic normal, the scene's lights "
      "with shadows, its environment.");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
                   "the radiance EXR to write (linear RGB)");
  cmd->add_option("scene_file", o->sceneFile, "a scene file (TOML, as for mdfbake preview); geometry.shape must be plane");
  std::string names;
  for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option("--scene", o->sceneName,
                  "a built-in scene: " + names + " (default: default; sphere scenes get a plane version)")
      ->check(CLI::IsMember(builtinSceneNames()));
  cmd->add_option("--variance", o->variance,
                  "the EXR of the variance of each pixel's mean (default: OUTPUT with .variance.exr)");
  cmd->add_option("--size", o->size, "image width and height in pixels (default: the scene's render.size)")
      ->check(CLI::Range(1, 16384));
  cmd->add_option("--spp", o->spp, "samples per pixel, stratified over the pixel")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  auto number = [&](const char* name, std::optional<double>& target, const char* help, double lo, double hi) {
    cmd->add_option_function<double>(name, [&target](double v) { target = v; }, help)->check(finiteRange(lo, hi));
  };
  number("--ex", o->ex, "material.ex: Ashikhmin-Shirley exponent along the brushing direction", 0, 1e8);
  number("--ey", o->ey, "material.ey: exponent across it", 0, 1e8);
  std::vector<std::string> metals;
  for (const auto& p : mdf::kMetalPresets) metals.emplace_back(p.name);
  auto* metal = cmd->add_option("--metal", o->metal, "material.metal: metal preset for F0 (Schlick's Fresnel)")
                    ->check(CLI::IsMember(metals));
  cmd->add_option("--f0", o->f0, "material.f0: linear RGB 'r,g,b' or one value in [0, 1]")->excludes(metal);
  cmd->add_option_function<uint64_t>("--pits", [o](uint64_t v) { o->pits = v; },
                                     "normal_map.pits.count: number of pits (0: a flat plane)")
      ->check(CLI::Range(uint64_t(0), uint64_t(5'000'000)));
  number("--radius", o->radius, "normal_map.pits.radius: pit radius, tile units", 1e-5, 0.49);
  number("--depth", o->depth, "normal_map.pits.depth: depth ratio in (0, 1]; 1 is a hemisphere", 1e-6, 1);
  cmd->add_option("--cells", o->cells,
                  "grid cells across a tile (default 0: ceil(8 / smallest radius), 8 vertices across a radius)")
      ->check(CLI::Range(0, 32768))
      ->capture_default_str();
  cmd->add_option("--environment", o->environment,
                  "environment.file: a lat-long EXR/HDR sampled through the BRDF, studio (procedural) or none");
  number("--env-intensity", o->envIntensity, "environment.intensity: scale of the environment's radiance", 0, 1e6);
  cmd->add_flag("--no-shadows", o->noShadows, "trace no shadow or visibility rays (a diagnostic)");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runReference(*o);
          }};
}

#endif  // MDF_HAVE_EMBREE

}  // namespace cli
