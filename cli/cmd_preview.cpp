// mdfbake preview: options to a bake::PreviewRequest, runPreview, printing (the stage is
// bake/preview.h).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <set>

#include "bake/overrides.h"
#include "bake/preview.h"
#include "commands.h"
#include "common.h"
#include "gl/preview_renderer.h"
#include "params_cli.h"
#include "scene/scene.h"
#include "stage_cli.h"

namespace cli {

namespace {

struct PreviewOptions {
  CommonOptions common;
  SceneChoice scene;
  bool printScene = false;
  bake::PreviewParams flags;
  std::set<std::string> given;
  bake::OverrideValues overrides;
};

void printCostTable(const nlohmann::json& s) {
  const nlohmann::json& timing = s["timing"];
  if (timing.empty()) return;
  std::string head = fmt::format("{:<10}", "Tech"), cost = fmt::format("{:<10}", "Cost"),
              fps = fmt::format("{:<10}", "FPS"), ms = fmt::format("{:<10}", "ms/frame");
  for (const auto& r : timing) {
    const std::string name = r["technique"];
    const int w = std::max<int>(9, int(name.size()) + 2);
    head += fmt::format("{:>{}}", name, w);
    cost += fmt::format("{:>{}.3f}", r["cost"].get<double>(), w);
    fps += fmt::format("{:>{}.1f}", r["fps"].get<double>(), w);
    ms += fmt::format("{:>{}.3f}", r["msPerFrame"].get<double>(), w);
  }
  const int size = s["size"];
  std::cout << fmt::format(
      "Cost relative to Gouraud at {}x{}, {} frames each after {} of warm-up ({}):\n", size, size,
      s["frames"].get<int>(), s["warmup"].get<int>(), s["gl"].get<std::string>());
  std::cout << head << "\n" << cost << "\n" << fps << "\n" << ms << "\n";
}

int runPreviewCommand(const PreviewOptions& o) {
  if (!o.scene.file.empty() && !o.scene.name.empty())
    throw UsageError(
        fmt::format("give a scene file ({}) or --scene {}, not both", o.scene.file, o.scene.name));
  if (o.printScene) {
    std::cout << scene::builtinSceneText(o.scene.name.empty() ? "default" : o.scene.name);
    return kExitOk;
  }
  bake::PreviewRequest rq;
  rq.scene = o.scene.file.empty()
                 ? scene::builtinScene(o.scene.name.empty() ? "default" : o.scene.name)
                 : scene::loadScene(o.scene.file, &bake::stageTableChecks());
  bake::applyOverrides(bake::previewOverrides(), o.overrides, rq.scene);
  rq.params = bake::stageParams(bake::previewTable(), rq.scene, o.flags, o.given);
  rq.sheet = o.common.output.empty() ? "preview.png" : o.common.output;
  // The cost table is asked for by --json or by --frames on the command line.
  rq.timing = o.common.json || o.given.count("frames");
  Progress progress("preview", o.common.quiet || o.common.json);
  const bake::StageResult r = bake::runPreview(rq, progress);
  progress.finish();
  if (o.common.json) {
    printJson("preview", r.summary);
    return kExitOk;
  }
  if (!o.common.quiet)
    std::fprintf(stderr, "mdfbake preview: wrote %s and %zu EXR + PNG pairs beside it (%.2f s)\n",
                 rq.sheet.c_str(), r.summary["images"].size(),
                 r.summary["imageSeconds"].get<double>());
  printCostTable(r.summary);
  return kExitOk;
}

}  // namespace

Command registerPreview(CLI::App& root) {
  auto o = std::make_shared<PreviewOptions>();
  CLI::App* cmd = root.add_subcommand(
      "preview",
      "Render a scene headless with OpenGL 4.5 core (OSMesa or EGL) by each technique: "
      "per-technique EXR and PNG, a labelled contact sheet and, with --frames or --json, the "
      "cost table of Kang 2010, figure 14.");
  addCommonOptions(
      *cmd, o->common, kOutput | kQuiet | kJson,
      "the contact sheet (.png, .exr, .jpg, .tif; default preview.png); the per-technique "
      "images are written beside it as <stem>_<technique>.exr and .png");
  addSceneOptions(*cmd, o->scene, "a scene file (TOML); see the man page for its keys", "");
  cmd->add_flag("--print-scene", o->printScene,
                "print the built-in scene's TOML (the default one, or --scene) and exit");
  addParams(*cmd, bake::previewTable(), o->flags, &o->given);
  addOverrides(*cmd, bake::previewOverrides(), o->overrides);
  return {cmd, [o] { return runPreviewCommand(*o); }};
}

}  // namespace cli
