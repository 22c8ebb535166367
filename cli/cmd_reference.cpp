// mdfbake reference: the ray-traced ground truth (render/reference.h) of a pitted metal
// plane: the real micro-geometry of libscratch's pits traced with Embree, the undeformed
// Ashikhmin–Shirley BRDF in the frame of the analytic normal, direct light with shadow
// rays, the environment by importance sampling. Writes the radiance and the variance of
// each pixel's mean as EXR.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <string>

#include "commands.h"
#include "common.h"

#ifdef MDF_HAVE_EMBREE
#include "mdf/metals.h"
#include "render/image_io.h"
#include "render/reference.h"
#include "render/reference_pits.h"
#include "scratch/generate.h"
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
  MaterialOptions material;
  std::filesystem::path variance;
  int size = 256;
  int spp = 64;
  uint64_t pits = 300;
  double radius = 0.02, depth = 0.8;
  int cells = 0;
  double lightElevation = 35, lightAzimuth = 120, lightIrradiance = 3;
  std::filesystem::path environment;
  double environmentIntensity = 1;
  bool noShadows = false;
};

std::filesystem::path defaultVariancePath(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p.replace_extension();
  return p.string() + ".variance.exr";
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

  render::ReferenceScene scene;
  scene.lobe = {o.material.ex, o.material.ey};
  scene.f0 = o.material.parsedF0();

  // The pits: libscratch's generator, random placement, seeded by --seed.
  scratch::PitDistribution dist;
  dist.radius = scratch::Range::fixed(o.radius);
  dist.depth = scratch::Range::fixed(o.depth);
  scratch::GenerateOptions gen;
  gen.count = o.pits;
  gen.seed = o.common.seed;
  std::shared_ptr<const scratch::PitField> field;
  try {
    scratch::validateDistribution(dist);
    field = std::make_shared<const scratch::PitField>(scratch::generatePits(dist, gen));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--radius/--depth/--pits: ") + e.what());
  }
  if (o.pits > 0) scene.surface.field = render::pitSurface(field);
  scene.surface.cellsPerTile = o.cells;
  const int cells = scene.surface.cells();
  const double vertices = std::pow(double(cells) + 1, 2);
  // Vertices (12 bytes) plus Embree's grid BVH (measured: about 20 bytes a vertex more).
  checkMemory(fmt::format("--cells {} (radius {})", cells, o.radius),
              vertices * 40.0 + double(o.size) * o.size * 3 * 4 * 4);

  // A pinhole camera looking down at the tile from 60° above the horizon; the view stays
  // inside the tile.
  scene.camera.projection = render::Camera::Projection::Pinhole;
  scene.camera.position = render::Vec3d(0, -0.35, 0.6);
  scene.camera.target = render::Vec3d(0, 0, 0);
  scene.camera.up = render::Vec3d(0, 0, 1);
  scene.camera.fovY = 40;
  if (o.lightIrradiance > 0) {
    const double el = o.lightElevation * std::numbers::pi / 180, az = o.lightAzimuth * std::numbers::pi / 180;
    scene.directionalLights.push_back(
        {render::Vec3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)),
         render::Vec3d(o.lightIrradiance)});
  }
  if (!o.environment.empty()) {
    render::Environment env;
    try {
      env.image = render::readImage(o.environment);
    } catch (const std::exception& e) {
      throw UsageError("--environment " + o.environment.string() + ": " + e.what());
    }
    if (env.image.channels < 3)
      throw UsageError("--environment " + o.environment.string() + ": a lat-long RGB image is needed, it has " +
                       std::to_string(env.image.channels) + " channel(s)");
    env.intensity = o.environmentIntensity;
    scene.environment = std::move(env);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const auto rays = render::buildPlaneScene(scene.surface);
  const double buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::ReferenceSettings st;
  st.width = st.height = o.size;
  st.spp = o.spp;
  st.seed = o.common.seed;
  st.shadows = !o.noShadows;
  Progress progress(fmt::format("reference {}x{} {} spp", o.size, o.size, o.spp), o.common.quiet);
  st.progress = [&](double f) { return progress.update(f); };
  render::ReferenceImage image = render::renderReference(scene, *rays, st);
  progress.finish();
  if (image.cancelled || interrupted()) {
    std::fprintf(stderr, "mdfbake reference: interrupted; nothing written\n");
    return kExitInterrupted;
  }

  const std::map<std::string, std::string> attributes = {
      {"mdfbake:command", "reference"},
      {"mdfbake:renderer", render::RayScene::backendName()},
      {"mdfbake:spp", std::to_string(o.spp)},
      {"mdfbake:seed", std::to_string(o.common.seed)},
      {"mdfbake:ex", formatNumber(o.material.ex)},
      {"mdfbake:ey", formatNumber(o.material.ey)},
      {"mdfbake:f0", fmt::format("{},{},{}", formatNumber(scene.f0.x), formatNumber(scene.f0.y),
                                 formatNumber(scene.f0.z))},
      {"mdfbake:pits", std::to_string(o.pits)},
      {"mdfbake:radius", formatNumber(o.radius)},
      {"mdfbake:depth", formatNumber(o.depth)},
      {"mdfbake:cells", std::to_string(cells)},
      {"mdfbake:shadows", o.noShadows ? "off" : "on"},
      {"mdfbake:version", MDFBAKE_VERSION},
  };
  image.radiance.attributes = attributes;
  image.variance.attributes = attributes;
  image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
  render::writeImage(o.common.output, image.radiance);
  render::writeImage(variancePath, image.variance);

  const double raysPerSecond = double(image.stats.rays()) / std::max(image.stats.seconds, 1e-9);
  if (o.common.json)
    std::cout << fmt::format(
        "{{\"command\":\"reference\",\"output\":\"{}\",\"variance\":\"{}\",\"width\":{},\"height\":{},\"spp\":{},"
        "\"seed\":{},\"cells\":{},\"embreeBytes\":{},\"buildSeconds\":{:.6f},\"renderSeconds\":{:.6f},"
        "\"rays\":{},\"raysPerSecond\":{:.0f}}}\n",
        o.common.output.string(), variancePath.string(), o.size, o.size, o.spp, o.common.seed, cells,
        rays->memoryBytes(), buildSeconds, image.stats.seconds, image.stats.rays(), raysPerSecond);
  else if (!o.common.quiet)
    std::fprintf(stderr, "mdfbake reference: wrote %s and %s (%dx%d, %d spp, %.2f s, %.2f Mrays/s)\n",
                 o.common.output.c_str(), variancePath.c_str(), o.size, o.size, o.spp, image.stats.seconds,
                 raysPerSecond * 1e-6);
  return kExitOk;
}

}  // namespace

Command registerReference(CLI::App& root) {
  auto o = std::make_shared<ReferenceOptions>();
  CLI::App* cmd = root.add_subcommand(
      "reference",
      "Ray-trace the ground truth of a pitted metal plane with Embree: the real micro-geometry, "
      "the Ashikhmin-Shirley BRDF in the frame of the analytic normal, shadows, the environment.");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
                   "the radiance EXR to write (linear RGB)");
  cmd->add_option("--variance", o->variance,
                  "the EXR of the variance of each pixel's mean (default: OUTPUT with .variance.exr)");
  cmd->add_option("--size", o->size, "image width and height in pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  cmd->add_option("--spp", o->spp, "samples per pixel, stratified over the pixel")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--ex", o->material.ex, "Ashikhmin-Shirley exponent along the tangent (brushing) direction")
      ->check(finiteRange(0, 1e8))
      ->capture_default_str();
  cmd->add_option("--ey", o->material.ey, "Ashikhmin-Shirley exponent along the bitangent")
      ->check(finiteRange(0, 1e8))
      ->capture_default_str();
  std::vector<std::string> metals;
  for (const auto& p : mdf::kMetalPresets) metals.emplace_back(p.name);
  auto* metal = cmd->add_option("--metal", o->material.metal, "metal preset for F0 (Schlick's Fresnel)")
                    ->check(CLI::IsMember(metals))
                    ->capture_default_str();
  cmd->add_option("--f0", o->material.f0, "F0 as linear RGB 'r,g,b' or one value in [0, 1]")->excludes(metal);
  cmd->add_option("--pits", o->pits, "number of round pits on the tile (libscratch, placed at random)")
      ->check(CLI::Range(uint64_t(0), uint64_t(10'000'000)))
      ->capture_default_str();
  cmd->add_option("--radius", o->radius, "pit radius, tile units")
      ->check(finiteRange(1e-5, 0.49))
      ->capture_default_str();
  cmd->add_option("--depth", o->depth, "pit depth ratio in (0, 1]; 1 is a hemisphere")
      ->check(finiteRange(1e-6, 1))
      ->capture_default_str();
  cmd->add_option("--cells", o->cells,
                  "grid cells across the tile (default 0: ceil(8 / radius), 8 vertices across a radius)")
      ->check(CLI::Range(0, 32768))
      ->capture_default_str();
  cmd->add_option("--light-elevation", o->lightElevation, "directional light: degrees above the plane")
      ->check(finiteRange(-90, 90))
      ->capture_default_str();
  cmd->add_option("--light-azimuth", o->lightAzimuth, "directional light: degrees from +x (the brushing direction)")
      ->check(finiteRange(-360, 360))
      ->capture_default_str();
  cmd->add_option("--light-irradiance", o->lightIrradiance, "directional light: irradiance (0: no light)")
      ->check(finiteRange(0, 1e6))
      ->capture_default_str();
  cmd->add_option("--environment", o->environment, "lat-long environment map (EXR, HDR), sampled through the BRDF");
  cmd->add_option("--env-intensity", o->environmentIntensity, "scale of the environment's radiance")
      ->check(finiteRange(0, 1e6))
      ->capture_default_str();
  cmd->add_flag("--no-shadows", o->noShadows, "trace no shadow or visibility rays (a diagnostic)");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runReference(*o);
          }};
}

#endif  // MDF_HAVE_EMBREE

}  // namespace cli
