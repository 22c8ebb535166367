// The scene model of every stage and of mdfbake bake: a TOML file or a built-in scene
// (the files of docs/scenes, embedded at build time), as typed values; the files it names
// are read and its maps made by libbake (bake/assets.h, bake/surface.h). Every setting of a scene
// file is documented in man/mdfbake.1 (SCENE FILES).
//
// Scene files are strict: an unknown key, a value of the wrong type or out of range is a
// SceneError "file:line: key: what is allowed" (the CLI exits with status 2); a file's
// errors are reported together, up to kMaxSceneErrors of them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "files/input_file.h"
#include "mdf/lut.h"
#include "mdf/vec.h"
#include "scene/lut_params.h"
#include "scene/params.h"
#include "scene/pits_params.h"

namespace scene {

// Bad scene input: a key, a value, a file the scene names. A scene file's errors are
// in `diagnostics` (the first kMaxSceneErrors, by line; `total` counts them all), and
// what() is their lines, "file:line: key ...: what is allowed", one a line, then
// "N more errors" past the limit. An error not of the file's text has no diagnostics.
struct SceneError : render::InputError {
  using render::InputError::InputError;
  SceneError(std::vector<Diagnostic> all);
  std::vector<Diagnostic> diagnostics;
  size_t total = 0;
};

// The errors of one scene file shown at most (the rest are counted).
inline constexpr size_t kMaxSceneErrors = 20;

// A scene file is text of a few kilobytes; past this it is refused unread.
inline constexpr uint64_t kMaxSceneBytes = uint64_t(1) << 20;

struct SceneLight {
  bool point = false;
  mdf::Vec3<double> direction{-0.5, 0.6, 0.8};  // directional: towards the light, world space
  mdf::Vec3<double> position{0, 2, 2};          // point
  mdf::Vec3<double> color{1, 1, 1};
  double intensity = 3;  // directional: irradiance; point: intensity (irradiance at distance 1)
};

// [normal_map.pits]: the parameters of the pits stage (scene/pits_params.h, read by
// pitsTable()), the keys the file gave (a preset fills the others) with where, and the
// parameters resolved once for the stages (resolvePits). The table's convention is
// [normal_map] convention when only that one is given.
struct ScenePits {
  PitsParams params;
  std::set<std::string> given;
  GivenKeys where;  // the keys of the file, each with its place
  SourceLoc table;  // the table's header: key "normal_map.pits"
  ResolvedPits resolved;
  // Resolves params and given into resolved: where the scene is read, and again where a
  // command's flags change params (cli/cmd_reference.cpp, cmd_export.cpp). Throws
  // ParamConflict.
  void resolve();
};

struct SceneVariation {
  std::string label;
  double ex = 0, ey = 0;
};

// [outputs]: what `mdfbake bake` writes (the other subcommands ignore it). Paths are
// as written in the file (relative to `dir`); Scene::at("outputs.<key>") says where.
struct SceneOutputs {
  std::string dir = "out";                         // relative to the scene file
  std::string normalMap, heightMap, ids, moments;  // mdfbake pits
  std::string lut, lutWarp;                        // mdfbake lut (content mdf, warp)
  std::string preview, costTable;                  // mdfbake preview
  std::string reference, report;                   // mdfbake reference, report
  std::string roughnessMap, anisotropyMap;         // mdfbake export (bake/export.h): PNG
  std::string exponents, normalKtx2, normalMips;   // EXR, KTX2, tiled mip-mapped EXR
  std::string momentsMips;                         // the slope moments' mipped EXR
  std::string gltf;                                // glTF 2.0, its textures beside it
  std::string shader;                              // the GLSL include (bake/shader.h)
};

// A file the scene names as an input, with the key and line that name it.
struct SceneInput {
  std::string key;  // "environment.file", "lut.mdf_file", ...
  int line = 0;
  std::filesystem::path path;
};

struct Scene {
  std::string name;   // built-in name or the file's path
  std::string title;  // above the contact sheet
  // Where each key of the file was written ("camera.position"; of [[light]], the last).
  GivenKeys where;
  // where[key], or {name, 0, key} for a key the file does not give.
  SourceLoc at(const std::string& key) const;

  // [render]
  int size = 512;
  double exposure = 1;
  mdf::Vec3<double> background{0.02, 0.02, 0.025};
  std::vector<std::string> techniques;  // empty: all
  // render.filter, "none" or "moments" (MATH.md section 16): one for every technique, or
  // one per render.techniques entry; empty: none.
  std::vector<std::string> filters;

  // [geometry]
  std::string shape = "sphere";  // plane | sphere | torus; ignored where meshFile is given
  // mesh: a .obj, .gltf or .glb file (meshio/mesh_file.h), its node (or mesh, or OBJ
  // object) named by meshNode; at("geometry.mesh") says where, for messages.
  std::filesystem::path meshFile;
  std::string meshNode;
  double radius = 1, minorRadius = 0.4, planeSize = 2;
  int segments = 96;
  mdf::Vec3<double> rotationDeg{0, 0, 0};  // applied x, then y, then z

  // [camera]; cameraSet: the scene has a [camera] table (else a mesh is framed on its bounds)
  bool cameraSet = false;
  mdf::Vec3<double> cameraPosition{0, 0, 3.6}, cameraTarget{0, 0, 0}, cameraUp{0, 1, 0};
  double fovDeg = 35;

  // [[light]]
  std::vector<SceneLight> lights;

  // [environment]: a lat-long EXR/HDR file, or a procedural one ("studio")
  std::filesystem::path environmentFile;
  std::string environmentProcedural;
  double environmentIntensity = 1;
  int environmentSamples = 16;

  // [material]
  double ex = 200, ey = 10;  // Kang 2010, figure 2 (b)
  std::string metal = "aluminium";
  std::optional<mdf::Vec3<double>> f0;
  double brushingDeg = 0;

  // [[variation]]: the same scene with other exponents (figure 3); empty: the material
  std::vector<SceneVariation> variations;

  // [normal_map]: a file (from mdfbake pits) or [normal_map.pits]
  std::filesystem::path normalMapFile;
  bool normalMapDirectX = false;
  double tilingU = 1, tilingV = 1;
  // Physical size (MATH.md section 14), instead of tiling: texels of the map per scene
  // unit, or scene units per tile of the map; 0 where not given.
  double texelDensity = 0, tileSize = 0;
  std::optional<ScenePits> pits;

  // [lut]: the tables of the lut-mdf and lut-warp techniques, baked in place or read.
  // lut: read by lutTable() (scene/lut_params.h), ex and ey those of [material], content
  // mdf; variant mdf | mdf-jacobian for lut-warp, any variant for lut-mdf.
  LutParams lut;
  std::filesystem::path lutMdfFile, lutWarpFile;

  // Every file named by the keys above, in the order given.
  std::vector<SceneInput> inputs;

  // [outputs]: empty when the scene has no such table.
  std::optional<SceneOutputs> outputs;

  // The stages' own tables ([preview], [reference], [report], [export], [shader]), read by
  // each stage with its ParamTable; absent tables are not here.
  std::map<std::string, RawTable> stageTables;

  bool hasNormalMap() const { return !normalMapFile.empty() || pits.has_value(); }
  bool hasEnvironment() const { return !environmentFile.empty() || !environmentProcedural.empty(); }
};

// The readers of the stage tables kept raw above, which live with their stages (libbake's
// ParamTables): given to the parser, each appends its table's errors to the file's, so
// that a scene's errors come out together (bake/overrides.h stageTableChecks).
using StageTableCheck = std::function<void(const RawTable& table, const std::string& source,
                                           std::vector<Diagnostic>& errors)>;
using StageTableChecks = std::map<std::string, StageTableCheck>;

// Parses a scene. `sourceName` prefixes errors ("scene.toml:12: ..."); relative paths are
// resolved against baseDir; `checks` reads the stage tables it names. Throws SceneError
// with every error of the file.
Scene parseScene(std::string_view text, const std::string& sourceName,
                 const std::filesystem::path& baseDir, const StageTableChecks* checks = nullptr);
Scene loadScene(const std::filesystem::path& path, const StageTableChecks* checks = nullptr);

// The built-in scenes: default (a brushed metal sphere with pits), fig3, fig5, fig10,
// fig11, fig12, fig13 (Kang 2010's figures). Their TOML text doubles as an example.
const std::vector<std::string>& builtinSceneNames();
std::string_view builtinSceneText(std::string_view name);  // throws SceneError
Scene builtinScene(std::string_view name);

// What a scene file allows but likely does not mean, each at the key to change, for a
// scene that renders (no [outputs], or one of preview, cost_table, reference, report): one
// that lights nothing (no [[light]] and no environment, or all of zero intensity), a camera
// that sees none of the geometry (the shape's bounding sphere outside the view cone; a
// mesh, whose bounds the model does not know, and a scene without [camera] are framed
// and not checked). The bake prints them on standard error and goes on (exit 0).
std::vector<Diagnostic> sceneWarnings(const Scene& scene);

// [normal_map.pits] as resolved when it was read or last changed (ScenePits::resolve).
const ResolvedPits& resolveScenePits(const ScenePits& pits);

// The parameters of the lut stage for one of the scene's tables: [lut] with the
// material's ex, ey for content mdf; for content warp, which depends on neither the
// variant nor the lobe, those are left at the table's defaults (so that the file and its
// content key do not change with the material).
LutParams lutParamsOf(const Scene& scene, mdf::LutContent content);

// F0 of the scene's material: f0 when given, else the metal preset.
mdf::Vec3<double> sceneF0(const Scene& scene);

}  // namespace scene
