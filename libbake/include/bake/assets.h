// The in-memory inputs of a scene's stages: the files the scene names, read and checked
// (normal map, environment, geometry.mesh, LUT tables), and what is made in their place
// (the pits' normal map from the scene's surface, bake/surface.h; the procedural studio
// environment; the LUTs baked in place). libscene holds the scene as values; this is where
// its assets are made.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>

#include "bake/surface.h"
#include "geom/mesh.h"
#include "geom/mesh_uv.h"
#include "mdf/lut.h"
#include "oiio/image_io.h"
#include "scene/scene.h"
#include "scratch/pits.h"

namespace bake {

struct SceneAssets {
  std::optional<render::FloatImage> normalMap;  // RGB = (n + 1)/2
  // The surface's sub-texel LEAN slope moments (AssetNeeds::moments): 5 channels a texel
  // as scratch::RasterMaps::moments, the normal map's size. Empty for a map file, whose
  // moments are its texels' own slopes (MATH.md 10.8), what the preview makes by itself.
  std::optional<render::FloatImage> slopeMoments;
  std::optional<render::FloatImage> environment;  // lat-long RGB
  std::optional<render::Mesh> mesh;               // geometry.mesh, read and completed
  // [normal_map.pits]' pits as placed (AssetNeeds::pits), shared with the surface.
  std::shared_ptr<const scratch::PitField> pits;
  // The normal map's repeat over the geometry's UVs that the preview and the export use:
  // normal_map.tiling, or what texel_density / tile_size give (MATH.md section 14).
  double tilingU = 1, tilingV = 1;
  // geometry.mesh's UVs: their stretch (warning above kUvAnisotropyWarning), and the
  // charts made where the file had none (0: the file's UVs).
  std::optional<render::UvStretch> uvStretch;
  size_t generatedUvCharts = 0;
};

// The anisotropic UV stretch σmax/σmin above which round pits visibly turn into ellipses
// on the surface (a 25 % longer axis): the bake warns where a mesh's UVs exceed it.
constexpr double kUvAnisotropyWarning = 1.25;

// What a stage takes of the assets.
struct AssetNeeds {
  bool normalMap = true;  // the file read, or the pits' map drawn
  bool pits = false;      // the placed pits of [normal_map.pits]
  bool moments = false;   // the surface's slope moments (the filtered techniques, MATH.md 16)
};

// Reads or makes the normal map and the environment, and reads geometry.mesh (making
// UVs where it has none, render/mesh_uv.h). The pits come from `surface` (the bake's
// one surface of the scene) or, when null, from a surface made here; so do the moments,
// from `surface` even where the normal map is a file (the pits stage's, drawn from it). Throws
// SceneError for a file that cannot be read or has the wrong shape, naming the scene key.
SceneAssets loadSceneAssets(const scene::Scene& scene, const AssetNeeds& needs = {},
                            SurfaceSource* surface = nullptr);

// The pits' normal map as the preview samples it: the surface's normals renormalised,
// RGB = (n + 1)/2, OpenGL convention (in memory, not a file).
render::FloatImage surfaceNormalImage(const Surface& surface);

// The surface's slope moments as the preview samples them (render::PreviewSetup::
// slopeMoments): 5 channels, row 0 on top. Throws std::invalid_argument where the surface
// was drawn without them.
render::FloatImage surfaceMomentsImage(const Surface& surface);

// Reads the file of one of scene.inputs as the stages will and checks its contents (a map's
// pixels and shape, a mesh, a table's header against the material), discarding what was
// read: how a bake checks every input before its first write. Throws SceneError
// "scene:line: key file: what is wrong".
void checkSceneInput(const scene::Scene& scene, const scene::SceneInput& in);

// Sets a.tilingU, a.tilingV from normal_map.tiling or the physical size (MATH.md section
// 14), which needs a.uvStretch for a mesh and a.normalMap for texel_density over a map
// file. Throws SceneError for a repeat outside [1e-4, 1e4]. loadSceneAssets calls it.
void resolveTiling(const scene::Scene& scene, SceneAssets& a);

// The lut techniques' tables for the exponents (ex, ey): read from the scene's files when
// given (checked against layout v1 and the content), else baked with mdf::tabulate.
mdf::LutImage sceneLut(const scene::Scene& scene, mdf::LutContent content, double ex, double ey);

}  // namespace bake
