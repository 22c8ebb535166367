#include "report/scene_reference.h"

#include <fmt/format.h>
#include <glm/glm.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>

#include "bake/overrides.h"
#include "bake/reference.h"
#include "reference/reference_pits.h"
#include "stage_util.h"

namespace bake {

namespace {

glm::dmat3 rotationAbout(int axis, double degrees) {
  const double a = degrees * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  glm::dmat3 m(1.0);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  // Column-major: m[col][row]. Counter-clockwise about `axis` (glm::rotate's sense).
  m[i][i] = c;
  m[i][j] = s;
  m[j][i] = -s;
  m[j][j] = c;
  return m;
}

std::string vec(const mdf::Vec3<double>& v) {
  return fmt::format("{},{},{}", num(v.x), num(v.y), num(v.z));
}

}  // namespace

glm::dmat3 sceneRotation(const Scene& s) {
  return rotationAbout(2, s.rotationDeg.z) * rotationAbout(1, s.rotationDeg.y) *
         rotationAbout(0, s.rotationDeg.x);
}

Scene referenceBuiltinScene(const std::string& name) {
  Scene s = scene::builtinScene(name);
  if (!s.variations.empty()) {
    s.ex = s.variations[0].ex;
    s.ey = s.variations[0].ey;
    s.variations.clear();
    s.title += " (its first variation for the reference)";
  }
  return s;
}

TracedScene referenceScene(const Scene& s, const SceneAssets& assets,
                           const ReferenceSceneOptions& options) {
  checkTraceable(s);
  if (s.shape == "plane" && assets.tilingU != assets.tilingV)
    throw InputError(fmt::format(
        "{}: normal_map.tiling = [{}, {}]: the reference needs the same tiling in u and v "
        "on a plane (a stretched field has other normals than its map)",
        s.name, assets.tilingU, assets.tilingV));
  if (!s.variations.empty() &&
      (s.variations.size() > 1 || s.variations[0].ex != s.ex || s.variations[0].ey != s.ey))
    throw InputError(fmt::format(
        "{}: [[variation]]: the reference renders one material; remove the variations", s.name));
  TracedScene out;
  render::ReferenceScene& r = out.scene;
  const glm::dmat3 m = sceneRotation(s), mt = glm::transpose(m);

  r.surface.tileSize = s.planeSize / assets.tilingU;
  r.surface.tilesX = r.surface.tilesY = assets.tilingU;
  r.surface.cellsPerTile = options.cellsPerTile;
  if (s.pits) {
    out.pits = assets.pits;  // placed by loadSceneAssets (AssetNeeds::pits)
    r.surface.field = render::pitSurface(out.pits);
  }
  if (s.shape != "plane") {
    // The preview's mesh (preview_setup.cpp: makeSphere, makeTorus with its uRepeat 3)
    // traced on its own shape, the pits at the texture's (u, v) (MATH.md section 13).
    render::CurvedSurface c;
    c.shape = s.shape == "torus" ? render::CurvedSurface::Shape::Torus
                                 : render::CurvedSurface::Shape::Sphere;
    c.radius = s.radius;
    c.minorRadius = s.minorRadius;
    c.tilingU = assets.tilingU;
    c.tilingV = assets.tilingV;
    c.field = r.surface.field;
    c.cellsPerTile = options.cellsPerTile;
    if (c.shape == render::CurvedSurface::Shape::Torus && !(c.minorRadius < c.radius))
      throw InputError(
          fmt::format("{}: geometry.minor_radius = {}: the reference traces a torus with a hole "
                      "(minor_radius < radius = {})",
                      s.name, s.minorRadius, s.radius));
    r.curved = std::move(c);
  }
  r.lobe = {s.ex, s.ey};
  r.f0 = sceneF0(s);
  r.brushing = s.brushingDeg * std::numbers::pi / 180;

  r.camera.projection = render::Camera::Projection::Pinhole;
  r.camera.position = mt * s.cameraPosition;
  r.camera.target = mt * s.cameraTarget;
  r.camera.up = mt * s.cameraUp;
  r.camera.fovY = s.fovDeg;

  for (const SceneLight& l : s.lights) {
    if (l.point)
      r.pointLights.push_back({mt * l.position, l.color * l.intensity});
    else
      r.directionalLights.push_back({mt * l.direction, l.color * l.intensity});
  }
  if (assets.environment) {
    render::Environment env;
    env.image = *assets.environment;
    env.intensity = s.environmentIntensity;
    env.toEnvironment = m;
    r.environment = std::move(env);
  }
  // The preview clears to the background colour; it never shows the environment behind.
  r.background = s.background;
  return out;
}

Scene loadReferenceScene(const std::string& file, const std::string& name) {
  if (!file.empty() && !name.empty())
    throw InputError(fmt::format("give a scene file ({}) or --scene {}, not both", file, name));
  return file.empty() ? referenceBuiltinScene(name.empty() ? "default" : name)
                      : scene::loadScene(file, &stageTableChecks());
}

ReferenceRun runReferenceRender(const TracedScene& traced,
                                const render::ReferenceSettings& settings) {
  ReferenceRun run;
  run.cells = referenceCells(traced.scene);
  const auto t0 = std::chrono::steady_clock::now();
  const auto rays = render::buildReferenceRays(traced.scene);
  run.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.embreeBytes = rays->memoryBytes();
  run.image = render::renderReference(traced.scene, *rays, settings);
  return run;
}

std::map<std::string, std::string> referenceAttributes(const Scene& s, const TracedScene& traced,
                                                       const ReferenceRun& run, int spp,
                                                       uint64_t seed, bool shadows,
                                                       const std::string& key) {
  const mdf::Vec3<double> f0 = traced.scene.f0;
  std::map<std::string, std::string> a = {
      {"mdfbake:command", "reference"},
      {"mdfbake:renderer", render::RayScene::backendName()},
      {"mdfbake:scene", sceneLabel(s)},
      {"mdfbake:spp", std::to_string(spp)},
      {"mdfbake:seed", std::to_string(seed)},
      {"mdfbake:ex", num(s.ex)},
      {"mdfbake:ey", num(s.ey)},
      {"mdfbake:f0", vec(f0)},
      {"mdfbake:pits", std::to_string(traced.pits ? traced.pits->pits().size() : 0)},
      {"mdfbake:cells", std::to_string(run.cells)},
      {"mdfbake:shadows", shadows ? "on" : "off"},
      {"mdfbake:version", MDFBAKE_VERSION},
  };
  if (!key.empty()) a["mdfbake:key"] = hashHex(key);
  return a;
}

std::string referenceCacheKey(const Scene& s, int size, int spp, uint64_t seed, int cellsPerTile,
                              bool shadows) {
  std::string k = fmt::format("v2;version={};size={};spp={};seed={};cells={};shadows={};",
                              MDFBAKE_VERSION, size, spp, seed, cellsPerTile, shadows ? 1 : 0);
  k += fmt::format("shape={};plane={};rotation={};camera={}/{}/{}/{};background={};", s.shape,
                   num(s.planeSize), vec(s.rotationDeg), vec(s.cameraPosition), vec(s.cameraTarget),
                   vec(s.cameraUp), num(s.fovDeg), vec(s.background));
  if (s.shape != "plane")
    k += fmt::format("radius={};minor={};", num(s.radius), num(s.minorRadius));
  for (const SceneLight& l : s.lights)
    k += fmt::format("light={},{},{},{};", l.point ? "point" : "dir",
                     vec(l.point ? l.position : l.direction), vec(l.color), num(l.intensity));
  k += fmt::format("ex={};ey={};f0={};brushing={};tiling={},{};", num(s.ex), num(s.ey),
                   vec(sceneF0(s)), num(s.brushingDeg), num(s.tilingU), num(s.tilingV));
  if (s.texelDensity > 0 || s.tileSize > 0)
    k += fmt::format("texel_density={};tile_size={};", num(s.texelDensity), num(s.tileSize));
  if (s.pits) {
    // The pits as resolved (a preset's values filled in), in the table's canonical text.
    std::string pits = scene::pitsTable().key(scene::resolveScenePits(*s.pits).params);
    for (char& c : pits)
      if (c == '\n') c = ',';
    k += "pits=" + pits + ";";
  }
  if (!s.environmentFile.empty()) {
    std::ifstream in(s.environmentFile, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    k += fmt::format("env=file:{},{};", hashHex(bytes), num(s.environmentIntensity));
  } else if (!s.environmentProcedural.empty()) {
    k += fmt::format("env={},{};", s.environmentProcedural, num(s.environmentIntensity));
  }
  return k;
}

int referenceCells(const render::ReferenceScene& scene) {
  return scene.curved ? scene.curved->cells() : scene.surface.cells();
}

double referenceVertices(const render::ReferenceScene& scene) {
  if (scene.curved) {
    const auto g = scene.curved->grid();
    return double(g[0] + 1) * double(g[1] + 1);
  }
  return std::pow(double(scene.surface.cells()) * scene.surface.tilesX + 1, 2);
}

std::string hashHex(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return fmt::format("{:016x}", h);
}

}  // namespace bake
