// mdfbake reference: options to a bake::ReferenceRequest, runReference, printing (the stage
// is bake/reference.h).
#include <fmt/format.h>

#include <memory>
#include <set>

#include "bake/reference.h"
#include "commands.h"
#include "common.h"
#include "params_cli.h"
#include "stage_cli.h"

namespace cli {

namespace {

struct ReferenceOptions {
  CommonOptions common;
  SceneChoice scene;
  std::filesystem::path variance;
  bake::ReferenceParams flags;
  std::set<std::string> given;
  bake::OverrideValues overrides;
};

int runReferenceCommand(const ReferenceOptions& o) {
  bake::ReferenceRequest rq;
  rq.output = o.common.output;
  rq.variance = o.variance;
  // The output paths first: a bad one fails before the scene is read.
  if (rq.output.empty()) throw UsageError("-o/--output: give the EXR file to write");
  rq.scene = bake::loadReferenceScene(o.scene.file, o.scene.name);
  bake::applyOverrides(bake::referenceOverrides(), o.overrides, rq.scene);
  rq.params = bake::stageParams(bake::referenceTable(), rq.scene, o.flags, o.given);
  Progress progress("reference", o.common.quiet || o.common.json);
  const bake::StageResult r = bake::runReference(rq, progress);
  progress.finish();
  const nlohmann::json& s = r.summary;
  if (s["nonFiniteSamples"].get<uint64_t>() > 0 && o.common.json)
    std::fprintf(stderr, "mdfbake reference: warning: %llu samples were not finite (a bug)\n",
                 static_cast<unsigned long long>(s["nonFiniteSamples"].get<uint64_t>()));
  if (o.common.json)
    printJson("reference", s);
  else if (!o.common.quiet)
    std::fprintf(stderr,
                 "mdfbake reference: wrote %s and %s (%dx%d, %d spp, %.2f s, %.2f Mrays/s)\n",
                 rq.output.c_str(), bake::variancePath(rq).c_str(), s["width"].get<int>(),
                 s["height"].get<int>(), s["spp"].get<int>(), s["renderSeconds"].get<double>(),
                 s["raysPerSecond"].get<double>() * 1e-6);
  return kExitOk;
}

}  // namespace

Command registerReference(CLI::App& root) {
  auto o = std::make_shared<ReferenceOptions>();
  CLI::App* cmd = root.add_subcommand(
      "reference",
      "Ray-trace the ground truth of a plane scene with Embree on the preview's camera: the real "
      "micro-geometry of the scene's pits, the Ashikhmin-Shirley BRDF in the frame of the "
      "analytic normal, the scene's lights with shadows, its environment.");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson,
                   "the radiance EXR to write (linear RGB)");
  addSceneOptions(*cmd, o->scene,
                  "a scene file (TOML, as for mdfbake preview); geometry.shape plane, sphere or "
                  "torus, no geometry.mesh",
                  "; fig3 with its first variation");
  cmd->add_option("--variance", o->variance,
                  "the EXR of the variance of each pixel's mean (default: OUTPUT with "
                  ".variance.exr)");
  addParams(*cmd, bake::referenceTable(), o->flags, &o->given);
  addOverrides(*cmd, bake::referenceOverrides(), o->overrides);
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runReferenceCommand(*o);
          }};
}

}  // namespace cli
