// mdfbake report: options to a bake::ReportRequest, runReport, printing (the stage is
// bake/report.h).
#include <fmt/format.h>

#include <memory>
#include <set>

#include "bake/reference.h"
#include "bake/report.h"
#include "commands.h"
#include "common.h"
#include "params_cli.h"
#include "stage_cli.h"

namespace cli {

namespace {

struct ReportOptions {
  CommonOptions common;
  SceneChoice scene;
  std::filesystem::path reference;
  bake::ReportParams flags;
  std::set<std::string> given;
};

int runReportCommand(const ReportOptions& o) {
  if (o.common.output.empty())
    throw UsageError("-o/--output: give the directory to write the report into");
  bake::ReportRequest rq;
  rq.scene = bake::loadReferenceScene(o.scene.file, o.scene.name);
  rq.params = bake::stageParams(bake::reportTable(), rq.scene, o.flags, o.given);
  rq.dir = o.common.output;
  rq.referenceExr = o.reference;
  Progress progress("report", o.common.quiet || o.common.json);
  const bake::StageResult r = bake::runReport(rq, progress);
  progress.finish();
  const nlohmann::json& s = r.summary;
  if (o.common.json) {
    printJson("report", s);
  } else if (!o.common.quiet) {
    const std::string how = s["referenceReused"].get<bool>()   ? "reused"
                            : s["referenceCached"].get<bool>() ? "cached"
                                                               : "traced";
    std::fprintf(stderr, "mdfbake report: reference %s; wrote %s, %s, %s, %s, %s, %s (%zu rows)\n",
                 how.c_str(), s["markdown"].get<std::string>().c_str(),
                 s["html"].get<std::string>().c_str(), s["csv"].get<std::string>().c_str(),
                 s["json"].get<std::string>().c_str(), s["plotSvg"].get<std::string>().c_str(),
                 s["contactSheet"].get<std::string>().c_str(), s["rows"].get<size_t>());
    const nlohmann::json& v = s["verdict"]["sentences"];
    std::fprintf(stderr, "mdfbake report: %s\nmdfbake report: %s\n",
                 v["ranking"].get<std::string>().c_str(), v["front"].get<std::string>().c_str());
    for (const auto& b : v["budgets"])
      std::fprintf(stderr, "mdfbake report: %s\n", b.get<std::string>().c_str());
    std::fprintf(stderr, "mdfbake report: %s\n", v["timer"].get<std::string>().c_str());
  }
  return kExitOk;
}

}  // namespace

Command registerReport(CLI::App& root) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "Compare the preview's techniques (1 spp and supersampled, LUTs at each resolution) with "
      "the Embree reference of a plane scene on the same camera: a verdict (the Pareto front of "
      "error against frame time, the most accurate technique within each frame budget relative "
      "to nmap, the error it ranks by), error, frame and bake times, the cost table of figure "
      "14 and the reference's convergence, as report.md/.csv/.json and one self-contained "
      "report.html, a plot (SVG, PNG) and a contact sheet with heat maps; the stability sweep "
      "in stability.md.");
  addCommonOptions(
      *cmd, o->common, kOutput | kThreads | kQuiet | kJson,
      "the directory to write the report into (created; the reference is cached there)");
  addSceneOptions(*cmd, o->scene,
                  "a scene file (TOML, as for mdfbake preview); geometry.shape plane, sphere or "
                  "torus, no geometry.mesh",
                  "; fig3 with its first variation");
  cmd->add_option("--reference", o->reference,
                  "a reference EXR from mdfbake reference (its variance beside it), used when its "
                  "parameters are the report's (size, spp, cells, seed, shadows on); else traced");
  addParams(*cmd, bake::reportTable(), o->flags, &o->given);
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runReportCommand(*o);
          }};
}

}  // namespace cli
