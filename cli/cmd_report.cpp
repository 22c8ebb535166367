// mdfbake report: the reference of a plane scene against the preview's techniques on the
// same camera, with the cost table, the reference's convergence and the stability sweep.
// The work is cli::runReport (report/report.h); this file parses the command line.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "common.h"

#ifdef MDF_HAVE_EMBREE
#include "report/report.h"
#include "report/scene_reference.h"
#include "scene.h"
#endif

namespace cli {

#ifndef MDF_HAVE_EMBREE
Command registerReport(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand(
      "report", "Compare the techniques with the reference (needs Embree: not built in)");
  cmd->allow_extras();
  return {cmd, []() -> int {
            throw std::runtime_error(
                "built without Embree: reconfigure with -DMDF_WITH_EMBREE=ON "
                "(Debian package libembree-dev)");
          }};
}
#else

namespace {

struct ReportOptions {
  CommonOptions common;
  std::string sceneFile, sceneName;
  int size = 256;
  int spp = 64;
  int cells = 0;
  int supersample = 4;
  int frames = 20;
  std::string techniques, lutResolutions, gl = "auto";
  bool noConvergence = false, noStability = false;
};

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

int runReportCommand(const ReportOptions& o) {
  if (o.common.output.empty())
    throw UsageError("-o/--output: give the directory to write the report into");
  ReportRequest rq;
  rq.scene = loadReferenceScene(o.sceneFile, o.sceneName);
  rq.size = o.size;
  rq.spp = o.spp;
  rq.seed = o.common.seed;
  rq.cellsPerTile = o.cells;
  rq.outputDir = o.common.output;
  rq.supersample = o.supersample;
  rq.frames = o.frames;
  rq.convergence = !o.noConvergence;
  rq.stability = !o.noStability;
  rq.gl = o.gl;
  rq.quiet = o.common.quiet || o.common.json;
  const std::vector<std::string> names = splitList(o.techniques.empty() ? "all" : o.techniques);
  if (!(names.size() == 1 && names[0] == "all"))
    for (const std::string& n : names) {
      const auto t = render::parseTechnique(n);
      if (!t) {
        std::string known;
        for (auto k : render::kAllTechniques)
          known += (known.empty() ? "" : ",") + std::string(render::techniqueName(k));
        throw UsageError(fmt::format("--techniques {}: unknown technique '{}' (known: {}, or all)",
                                     o.techniques, n, known));
      }
      rq.techniques.push_back(*t);
    }
  for (const std::string& r : splitList(o.lutResolutions)) {
    int m = 0, n = 0;
    char x = 0;
    std::istringstream in(r);
    if (!(in >> m >> x >> n) || x != 'x' || !in.eof() || m < 1 || m > 512 || n < 2 || n > 1024)
      throw UsageError("--lut-resolutions " + o.lutResolutions +
                       ": give MxN,... with 1 <= M <= 512 and 2 <= N <= 1024");
    rq.lutResolutions.push_back({m, n});
  }
  const ReportResult res = runReport(rq);
  if (o.common.json) {
    std::cout << fmt::format(
        "{{\"command\":\"report\",\"referenceCached\":{},\"markdown\":{},\"rows\":{}}}\n",
        res.referenceCached ? "true" : "false", jsonString(res.markdown.string()), res.rows.size());
  } else if (!o.common.quiet) {
    std::fprintf(stderr, "mdfbake report: reference %s; wrote %s, %s, %s, %s, %s (%zu rows)\n",
                 res.referenceCached ? "cached" : "rendered", res.markdown.c_str(), res.csv.c_str(),
                 res.json.c_str(), res.plot.c_str(), res.contactSheet.c_str(), res.rows.size());
  }
  return kExitOk;
}

}  // namespace

Command registerReport(CLI::App& root) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = root.add_subcommand("report",
                                      "Compare the preview's techniques (1 spp and supersampled, "
                                      "LUTs at each resolution) with the Embree "
                                      "reference of a plane scene on the same camera: error, frame "
                                      "and bake times, the cost table of figure 14, "
                                      "the reference's convergence and the stability sweep, as "
                                      "report.md/.csv/.json, a plot and a contact sheet.");
  addCommonOptions(
      *cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
      "the directory to write the report into (created; the reference is cached there)");
  cmd->add_option("scene_file", o->sceneFile,
                  "a scene file (TOML, as for mdfbake preview); geometry.shape must be plane");
  std::string names;
  for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option(
         "--scene", o->sceneName,
         "a built-in scene: " + names + " (default: default; sphere scenes get a plane version)")
      ->check(CLI::IsMember(builtinSceneNames()));
  cmd->add_option("--size", o->size, "image side in pixels")
      ->check(CLI::Range(8, 4096))
      ->capture_default_str();
  cmd->add_option("--spp", o->spp, "the reference's samples per pixel")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  cmd->add_option("--cells", o->cells,
                  "the reference's grid cells across a tile (0: ceil(8 / smallest radius))")
      ->check(CLI::Range(0, 32768))
      ->capture_default_str();
  cmd->add_option(
      "--techniques", o->techniques,
      "comma list of gouraud,aniso,nmap,frame,mdf,mdf-jacobian,mobius,lut-mdf,lut-warp, or all "
      "(default: all; gouraud is always timed)");
  cmd->add_option("--lut-resolutions", o->lutResolutions,
                  "LUT resolutions MxN,... (delta_res x h_res) for lut-mdf and lut-warp (default: "
                  "the scene's)");
  cmd->add_option("--supersample", o->supersample,
                  "N: the supersampled rows take NxN samples a pixel (1: none)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "frames timed per row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--gl", o->gl, "the GL backend: osmesa, egl or auto")
      ->check(CLI::IsMember({"auto", "osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_flag("--no-convergence", o->noConvergence,
                "skip the reference's convergence (renders at spp/16, spp/4)");
  cmd->add_flag("--no-stability", o->noStability,
                "skip the stability sweeps (CPU float and double, and GLSL)");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runReportCommand(*o);
          }};
}

#endif  // MDF_HAVE_EMBREE

}  // namespace cli
