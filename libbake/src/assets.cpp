// The in-memory inputs of a scene's stages (bake/assets.h).
#include "bake/assets.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "cgal/uv_charts.h"
#include "meshio/mesh_file.h"

namespace bake {

using scene::Scene;
using scene::SceneError;

namespace {

// A studio-like lat-long environment: a dark floor, a graded sky, two soft boxes and a
// bright strip on the horizon. Row 0 is straight up (the layout the shader expects).
render::FloatImage studioEnvironment(int width) {
  const int height = width / 2;
  render::FloatImage img;
  img.width = width;
  img.height = height;
  img.channels = 3;
  img.pixels.resize(size_t(width) * height * 3);
  auto box = [](double x, double lo, double hi, double soft) {
    const double a = std::clamp((x - lo) / soft, 0.0, 1.0),
                 b = std::clamp((hi - x) / soft, 0.0, 1.0);
    return std::min(a, b);
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width, v = (y + 0.5) / height;  // v = θ/π from the zenith
      double r = 0.15 + 0.25 * (1 - v), g = 0.17 + 0.27 * (1 - v), b = 0.22 + 0.35 * (1 - v);
      if (v > 0.5) r = g = b = 0.05 + 0.04 * std::sin(40 * u) * std::sin(40 * v);
      const double box1 = box(u, 0.20, 0.32, 0.01) * box(v, 0.18, 0.38, 0.01) * 12;
      const double box2 = box(u, 0.62, 0.70, 0.01) * box(v, 0.28, 0.45, 0.01) * 6;
      const double strip = box(v, 0.47, 0.5, 0.005) * 3;
      const double add = box1 + box2 + strip;
      float* p = &img.pixels[(size_t(y) * width + x) * 3];
      p[0] = float(r + add);
      p[1] = float(g + add);
      p[2] = float(b + add * 0.95);
    }
  return img;
}

render::FloatImage readNormalMapFile(const Scene& scene) {
  render::FloatImage map;
  try {
    map = render::readImage(scene.normalMapFile);
  } catch (const std::exception& e) {
    throw SceneError(fmt::format("normal_map.file {}: {}", scene.normalMapFile.string(), e.what()));
  }
  if (map.channels < 3)
    throw SceneError(
        fmt::format("normal_map.file {}: {} channel(s); a normal map has RGB = (n + 1)/2",
                    scene.normalMapFile.string(), map.channels));
  return map;
}

render::FloatImage readEnvironmentFile(const Scene& scene) {
  render::FloatImage env;
  try {
    env = render::readImage(scene.environmentFile);
  } catch (const std::exception& e) {
    throw SceneError(
        fmt::format("environment.file {}: {}", scene.environmentFile.string(), e.what()));
  }
  if (env.width != 2 * env.height)
    throw SceneError(
        fmt::format("environment.file {}: {}x{} is not a lat-long map (width = 2 x height)",
                    scene.environmentFile.string(), env.width, env.height));
  return env;
}

// geometry.mesh; `onNoUvs` makes the UVs of a mesh that has none (may be empty).
render::Mesh readMeshFile(const Scene& scene, const std::function<void(render::Mesh&)>& onNoUvs) {
  try {
    return render::loadMeshFile(scene.meshFile, scene.meshNode, render::meshFileLimits(), onNoUvs)
        .mesh;
  } catch (const render::MeshFileError& e) {
    throw SceneError(fmt::format("{}: {}", scene.at("geometry.mesh").stated(), e.what()));
  } catch (const std::invalid_argument& e) {
    throw SceneError(fmt::format("{}: {}: {}", scene.at("geometry.mesh").stated(),
                                 scene.meshFile.string(), e.what()));
  }
}

}  // namespace

render::FloatImage surfaceNormalImage(const Surface& surface) {
  const scratch::RasterMaps& maps = surface.maps;
  render::FloatImage img;
  img.width = maps.width;
  img.height = maps.rows;
  img.channels = 3;
  img.pixels.resize(maps.normal.size());
  for (size_t k = 0; k < maps.normal.size(); k += 3) {
    // The mean of the sub-sample normals, renormalised for the shader's (n + 1)/2.
    const double x = maps.normal[k], y = maps.normal[k + 1], z = maps.normal[k + 2];
    const double len = std::sqrt(x * x + y * y + z * z);
    const double n[3] = {len > 0 ? x / len : 0, len > 0 ? y / len : 0, len > 0 ? z / len : 1};
    for (int c = 0; c < 3; ++c) img.pixels[k + size_t(c)] = float((n[c] + 1) / 2);
  }
  return img;
}

render::FloatImage surfaceMomentsImage(const Surface& surface) {
  const scratch::RasterMaps& maps = surface.maps;
  if (maps.moments.size() != size_t(maps.width) * maps.rows * 5)
    throw std::invalid_argument("the surface was drawn without its slope moments");
  render::FloatImage img;
  img.width = maps.width;
  img.height = maps.rows;
  img.channels = 5;
  img.pixels = maps.moments;
  return img;
}

SceneAssets loadSceneAssets(const Scene& scene, const AssetNeeds& needs, SurfaceSource* surface) {
  SceneAssets a;
  std::optional<SurfaceSource> own;
  SurfaceChannels channels;
  channels.moments = needs.moments;
  if (scene.pits && !surface && (needs.normalMap || needs.pits || needs.moments))
    surface = &own.emplace(scene::resolveScenePits(*scene.pits), channels);
  // Asked before the first draw, so that the normals and the moments are drawn together.
  const bool moments = needs.moments && surface && !surface->fromFile();
  if (moments) surface->need(channels);
  if (needs.normalMap && !scene.normalMapFile.empty())
    a.normalMap = readNormalMapFile(scene);
  else if (needs.normalMap && scene.pits)
    a.normalMap = surfaceNormalImage(*surface->drawn(Progress::none()));
  if (needs.pits && scene.pits) a.pits = surface->placed(Progress::none())->field;
  if (moments) a.slopeMoments = surfaceMomentsImage(*surface->drawn(Progress::none()));
  if (!scene.environmentFile.empty())
    a.environment = readEnvironmentFile(scene);
  else if (scene.environmentProcedural == "studio")
    a.environment = studioEnvironment(512);
  if (!scene.meshFile.empty()) {
    a.mesh = readMeshFile(
        scene, [&](render::Mesh& m) { a.generatedUvCharts = render::generateUvs(m).charts; });
    a.uvStretch = render::uvStretch(*a.mesh, kUvAnisotropyWarning);
  }
  resolveTiling(scene, a);
  return a;
}

void checkSceneInput(const Scene& scene, const scene::SceneInput& in) {
  try {
    if (in.key == "normal_map.file") {
      readNormalMapFile(scene);
    } else if (in.key == "environment.file") {
      readEnvironmentFile(scene);
    } else if (in.key == "geometry.mesh") {
      readMeshFile(scene, {});
    } else if (in.key == "lut.mdf_file") {
      // The one table of the material (or of the first [[variation]], as the preview reads).
      const bool varied = !scene.variations.empty();
      sceneLut(scene, mdf::LutContent::Mdf, varied ? scene.variations[0].ex : scene.ex,
               varied ? scene.variations[0].ey : scene.ey);
    } else if (in.key == "lut.warp_file") {
      sceneLut(scene, mdf::LutContent::Warp, 0, 0);
    }
  } catch (const SceneError& e) {
    throw SceneError(fmt::format("{}:{}: {}", scene.name, in.line, e.what()));
  }
}

void resolveTiling(const Scene& scene, SceneAssets& a) {
  a.tilingU = scene.tilingU;
  a.tilingV = scene.tilingV;
  if (scene.texelDensity > 0 || scene.tileSize > 0) {
    // MATH.md section 14: L scene units per UV unit, from the surface over the UV area.
    double length = 0;
    if (a.uvStretch)
      length = a.uvStretch->scale > 0 ? 1 / a.uvStretch->scale : 0;
    else if (scene.shape == "plane")
      length = scene.planeSize;
    else if (scene.shape == "torus")
      length =
          std::sqrt(4 * std::numbers::pi * std::numbers::pi * scene.radius * scene.minorRadius / 3);
    else
      length =
          2 * std::sqrt(std::numbers::pi) * scene.radius;  // the sphere: 4 pi r² over UV area 1
    if (scene.tileSize > 0) {
      a.tilingU = a.tilingV = length / scene.tileSize;
    } else {
      // Texels per tile: the map's size (a file, or [normal_map.pits]' raster).
      double nu = 0, nv = 0;
      if (!scene.normalMapFile.empty() && a.normalMap) {
        nu = a.normalMap->width;
        nv = a.normalMap->height;
      } else if (scene.pits) {
        const scene::ResolvedPits rp = scene::resolveScenePits(*scene.pits);
        nu = rp.width;
        nv = rp.height;
      }
      a.tilingU = length * scene.texelDensity / nu;
      a.tilingV = length * scene.texelDensity / nv;
    }
    if (!(a.tilingU >= 1e-4 && a.tilingU <= 1e4 && a.tilingV >= 1e-4 && a.tilingV <= 1e4))
      throw SceneError(fmt::format(
          "{}: gives the map a repeat of {:g} x {:g} over the UVs (the surface spans "
          "{:g} scene units per UV unit); the repeat must be in [1e-4, 1e4]",
          scene.at(scene.texelDensity > 0 ? "normal_map.texel_density" : "normal_map.tile_size")
              .stated(),
          a.tilingU, a.tilingV, length));
  }
}

mdf::LutImage sceneLut(const Scene& scene, mdf::LutContent content, double ex, double ey) {
  const auto variant = mdf::parseVariant(scene.lut.variant);
  if (!variant) throw SceneError("lut.variant " + scene.lut.variant + ": unknown variant");
  const std::filesystem::path& file =
      content == mdf::LutContent::Mdf ? scene.lutMdfFile : scene.lutWarpFile;
  const char* key = content == mdf::LutContent::Mdf ? "lut.mdf_file" : "lut.warp_file";
  if (file.empty()) {
    const bool base = content == mdf::LutContent::Mdf && *variant == mdf::Variant::Aniso;
    return mdf::tabulate(content, *variant, {ex, ey},
                         {base ? 1 : int(scene.lut.deltaRes), int(scene.lut.hRes)});
  }
  render::FloatImage img;
  try {
    img = render::readImage(file);
  } catch (const std::exception& e) {
    throw SceneError(fmt::format("{} {}: {}", key, file.string(), e.what()));
  }
  auto attr = [&](const char* name) {
    const auto it = img.attributes.find(name);
    return it == img.attributes.end() ? std::string() : it->second;
  };
  if (attr("mdfbake:layout") != "v1" || attr("mdfbake:content") != mdf::lutContentName(content))
    throw SceneError(fmt::format("{} {}: not a table of `mdfbake lut --content {}` (layout v1)",
                                 key, file.string(), mdf::lutContentName(content)));
  // An mdf table holds one material: the variant and lobe of its header (bake/lut.h) must
  // be the scene's. The warp depends on neither.
  if (content == mdf::LutContent::Mdf) {
    const std::string material = fmt::format("variant {}, ex {}, ey {}", scene.lut.variant,
                                             scene::detail::toText(ex), scene::detail::toText(ey));
    const std::string baked = fmt::format("variant {}, ex {}, ey {}", attr("mdfbake:variant"),
                                          attr("mdfbake:ex"), attr("mdfbake:ey"));
    if (baked != material)
      throw SceneError(fmt::format(
          "{} {}: baked for {} (its header), but the scene's material is {} (lut.variant, "
          "material.ex, material.ey): bake the table again for this material",
          key, file.string(), baked, material));
  }
  mdf::LutImage lut;
  lut.content = content;
  lut.channels = mdf::LutLayout::channels(content);
  try {
    lut.layout = {std::stoi(attr("mdfbake:deltaRes")), std::stoi(attr("mdfbake:hRes"))};
  } catch (const std::exception&) {
    throw SceneError(fmt::format("{} {}: no mdfbake:deltaRes / mdfbake:hRes", key, file.string()));
  }
  if (img.width != lut.layout.side() || img.height != lut.layout.side() ||
      img.channels != lut.channels)
    throw SceneError(fmt::format("{} {}: {}x{}x{} does not match its layout", key, file.string(),
                                 img.width, img.height, img.channels));
  lut.pixels = std::move(img.pixels);
  return lut;
}

}  // namespace bake
