// mdfbake export: engine-ready files (glTF maps and material, KTX2, mip-mapped EXR) from
// a scene's [normal_map.pits] or the pits flags. Options to a bake::ExportRequest,
// runExport (bake/export.h), printing.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <set>

#include "bake/export.h"
#include "bake/overrides.h"
#include "commands.h"
#include "common.h"
#include "params_cli.h"
#include "scene/scene.h"
#include "stage_cli.h"

namespace cli {

namespace {

struct ExportOptions {
  CommonOptions common;
  SceneChoice scene;
  scene::PitsParams pits;
  std::set<std::string> pitsGiven;
  bake::ExportParams flags;
  std::set<std::string> given;
  bake::OverrideValues overrides;
  bake::ExportRequest request;
};

// The scene overrides that reach the export: the lobe, F0 and what the glTF draws.
const bake::OverrideTable& exportOverrides() {
  static const bake::OverrideTable table = [] {
    const std::set<std::string> names = {"ex", "ey", "brushing", "metal", "f0", "shape", "tiling"};
    bake::OverrideTable t;
    for (const bake::SceneOverride& o : bake::previewOverrides())
      if (names.count(o.info.name)) t.push_back(o);
    return t;
  }();
  return table;
}

int runExportCommand(ExportOptions& o) {
  if (!o.scene.file.empty() && !o.scene.name.empty())
    throw UsageError(
        fmt::format("give a scene file ({}) or --scene {}, not both", o.scene.file, o.scene.name));
  const bool sceneGiven = !o.scene.file.empty() || !o.scene.name.empty();
  bake::ExportRequest& rq = o.request;
  rq.scene = o.scene.file.empty()
                 ? scene::builtinScene(o.scene.name.empty() ? "default" : o.scene.name)
                 : scene::loadScene(o.scene.file, &bake::stageTableChecks());
  bake::applyOverrides(exportOverrides(), o.overrides, rq.scene);
  // The pits: the flags' alone when no scene is named, when --preset is given (a preset
  // replaces the scene's table) or when the scene has none; else the scene's
  // [normal_map.pits] with the flags given over it. No flag and no scene: the default
  // scene's.
  const bool flagsAlone =
      !o.pitsGiven.empty() && (!sceneGiven || o.pitsGiven.count("preset") || !rq.scene.pits);
  if (flagsAlone) {
    rq.scene.pits.emplace();
    rq.scene.pits->params = o.pits;
    rq.scene.pits->given = o.pitsGiven;
    rq.scene.normalMapFile.clear();
  } else if (rq.scene.pits) {
    for (const auto& p : scene::pitsTable().params())
      if (o.pitsGiven.count(p.info.name)) p.set(rq.scene.pits->params, p.get(o.pits));
    rq.scene.pits->given.insert(o.pitsGiven.begin(), o.pitsGiven.end());
  }
  if (rq.scene.pits && !o.pitsGiven.empty())
    rq.scene.pits->resolved = resolvePitsFlags(rq.scene.pits->params, rq.scene.pits->given);
  rq.params = bake::stageParams(bake::exportTable(), rq.scene, o.flags, o.given);

  Progress progress("export", o.common.quiet || o.common.json);
  bake::StageResult result;
  try {
    result = bake::runExport(rq, progress);
  } catch (const bake::Interrupted&) {
    progress.finish();
    std::fprintf(stderr, "mdfbake export: interrupted; nothing written\n");
    return kExitInterrupted;
  }
  progress.finish();
  const nlohmann::json& s = result.summary;
  if (o.common.json) {
    printJson("export", s);
    return kExitOk;
  }
  if (!o.common.quiet) {
    for (const auto& out : s["outputs"])
      progress.note(fmt::format("wrote {} ({})", out["path"].get<std::string>(),
                                out["output"].get<std::string>()));
    progress.note(fmt::format(
        "{}x{}, {} pits, {} mip levels; {:.3f} s to place, {:.3f} s to draw, "
        "{:.3f} s for the lobes, {:.3f} s for the mips, {:.3f} s to encode and write, {:.3f} s "
        "in all",
        s["width"].get<int>(), s["height"].get<int>(), s["pits"].get<uint64_t>(),
        s["mipLevels"].get<int>(), s["placeSeconds"].get<double>(), s["drawSeconds"].get<double>(),
        s["lobeSeconds"].get<double>(), s["mipSeconds"].get<double>(),
        s["writeSeconds"].get<double>(), s["totalSeconds"].get<double>()));
  }
  return kExitOk;
}

}  // namespace

Command registerExport(CLI::App& root) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = root.add_subcommand(
      "export",
      "Write engine-ready files from the surface of a scene's [normal_map.pits] or [normal_map] "
      "file (or of the pits flags): glTF roughness and KHR_materials_anisotropy maps, the widened "
      "lobe's exponents, "
      "unit normals with every mip level (KTX2, tiled mip-mapped EXR) and a glTF 2.0 material "
      "on the scene's geometry; with --target, the file sets of engines (gltf, unreal, "
      "unity-urp, unity-hdrp, godot) packed from the one surface. The same outputs are "
      "[outputs] keys of mdfbake bake, the targets [export] target.");
  addCommonOptions(*cmd, o->common, kThreads | kQuiet | kJson, "");
  addSceneOptions(*cmd, o->scene,
                  "a scene file (TOML): its [normal_map.pits], [material], [geometry] and "
                  "[export]; without one (and without --scene) the pits are the flags' alone",
                  "");
  addParams(*cmd, scene::pitsTable(), o->pits, &o->pitsGiven);
  addParams(*cmd, bake::exportTable(), o->flags, &o->given);
  // --target is repeatable: its values joined, one target a line (or a comma list).
  cmd->get_option("--target")->multi_option_policy(CLI::MultiOptionPolicy::Join);
  addOverrides(*cmd, exportOverrides(), o->overrides);
  bake::ExportRequest& r = o->request;
  cmd->add_option("--roughness-map", r.roughnessMap,
                  "write glTF's metallicRoughness texture (.png: G roughness, B metallic)");
  cmd->add_option("--anisotropy-map", r.anisotropyMap,
                  "write the KHR_materials_anisotropy texture (.png: RG direction, B strength)");
  cmd->add_option("--exponents", r.exponents,
                  "write the widened lobe per texel (.exr: float ex, ey, rotation)");
  cmd->add_option("--normal-ktx2", r.normalKtx2,
                  "write the unit normals with every mip level (.ktx2, --normal-format)");
  cmd->add_option("--normal-mips", r.normalMips,
                  "write the unit normals as a tiled, mip-mapped OpenEXR (.exr, as maketx does)");
  cmd->add_option("--moments-mips", r.momentsMips,
                  "write the slope moments with every mip level, the textures of the filtered "
                  "shader include (.exr: float R, G, B, A = E[sx], E[sy], E[sx^2], E[sy^2], "
                  "sxy = E[sx sy])");
  cmd->add_option("--gltf", r.gltf,
                  "write a glTF 2.0 material on the scene's geometry, its shape or "
                  "geometry.mesh with the mesh's UVs and tangents (.gltf or .glb; its textures "
                  "beside it)");
  cmd->add_option("--target-dir", r.targetDir,
                  "the directory of the --target file sets (default: the working directory)");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runExportCommand(*o);
          }};
}

}  // namespace cli
