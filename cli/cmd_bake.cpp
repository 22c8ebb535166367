// mdfbake bake: the main job. Reads scene files whose [outputs] table names what to
// write and runs exactly the stages those outputs need, in dependency order (pits before
// preview and reference, LUT before a lut preview, renders before the report), each
// only when its parameters or inputs changed since the last bake (bake/plan.h).
//
// Each stage is one of the other subcommands, run in this process with the arguments
// the scene translates to: the same validation, the same atomic writes, and nothing
// initialised that the stage does not use (no GL context without a preview, no Embree
// scene without a reference, no CGAL without blue-noise placement).
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>

#include "bake/plan.h"
#include "commands.h"
#include "common.h"
#include "render/atomic_file.h"
#include "scene.h"

extern char** environ;

namespace cli {

namespace {

namespace fs = std::filesystem;

struct BakeOptions {
  CommonOptions common;
  std::vector<std::string> scenes;
  bool force = false;
  bool dryRun = false;
  std::string depfile;
  bool allowOutside = false;
  int jobs = 1;
  std::string outDir;  // overrides [outputs] dir
};

// The built-in default job: the default scene's normal map, LUT, contact sheet and cost
// table into out/ (relative to the working directory).
SceneOutputs defaultOutputs() {
  SceneOutputs o;
  o.dir = "out";
  o.normalMap = "normal.png";
  o.lut = "lut.exr";
  o.preview = "preview.png";
  o.costTable = "cost.json";
  return o;
}

struct SceneJob {
  std::string source;  // the scene file, or "built-in default"
  fs::path file;       // empty for the built-in scene
  Scene scene;
  SceneOutputs outputs;
  fs::path dir;  // the output directory, absolute
};

std::string joinArgs(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

// A number as the shortest text that reads back to it (parameters hash the same
// whatever the formatting of the scene file).
std::string num(double v) {
  return formatNumber(v);
}

fs::path resolveOutput(const SceneJob& job, const std::string& key, const std::string& rel,
                       bool allowOutside) {
  const fs::path p = (job.dir / rel).lexically_normal();
  const auto line = job.outputs.lines.count(key) ? job.outputs.lines.at(key) : 0;
  if (!allowOutside) {
    const fs::path r = p.lexically_relative(job.dir);
    if (r.empty() || *r.begin() == "..")
      throw SceneError(
          fmt::format("{}:{}: outputs.{} = \"{}\" is outside the output directory {} "
                      "(--allow-outside permits it)",
                      job.source, line, key, rel, job.dir.string()));
  }
  return p;
}

// The scene text a render stage depends on: the whole scene without [outputs], and
// without the tables whose effect reaches the stage through another stage's outputs.
std::string canonicalScene(const SceneJob& job, bool dropPits, bool dropLut) {
  toml::table t;
  if (job.file.empty()) {
    t = toml::parse(builtinSceneText("default"));
  } else {
    t = toml::parse_file(job.file.string());
  }
  t.erase("outputs");
  if (dropLut) t.erase("lut");
  if (dropPits)
    if (toml::table* nm = t["normal_map"].as_table()) nm->erase("pits");
  std::ostringstream ss;
  ss << t;
  return ss.str();
}

// Runs a subcommand in this process; its standard output is returned, what it prints
// on standard error goes through. Throws on a non-zero status.
std::string runStage(const std::string& stage, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"mdfbake"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::ostringstream captured;
  std::streambuf* old = std::cout.rdbuf(captured.rdbuf());
  int status;
  try {
    status = runCommandLine(argv);
  } catch (...) {
    std::cout.rdbuf(old);
    throw;
  }
  std::cout.rdbuf(old);
  if (status == kExitInterrupted || interrupted()) throw std::runtime_error("interrupted");
  if (status != kExitOk)
    throw std::runtime_error(
        fmt::format("stage {} failed (exit status {}): mdfbake {}", stage, status, joinArgs(args)));
  return captured.str();
}

std::vector<std::string> sceneArgs(const SceneJob& job) {
  if (job.file.empty()) return {"--scene", "default"};
  return {job.file.string()};
}

// Translates the scene into the plan's stages.
void buildPlan(bake::Plan& plan, const SceneJob& job, bool allowOutside) {
  const SceneOutputs& o = job.outputs;
  const Scene& s = job.scene;
  auto out = [&](const char* key, const std::string& rel) {
    return resolveOutput(job, key, rel, allowOutside);
  };
  auto line = [&](const char* key) { return o.lines.count(key) ? o.lines.at(key) : 0; };

  // pits: the normal map (and height, ids, moments) from [normal_map.pits].
  fs::path normalMap;
  if (!o.normalMap.empty() || !o.heightMap.empty() || !o.ids.empty() || !o.moments.empty()) {
    const char* key = !o.normalMap.empty()   ? "normal_map"
                      : !o.heightMap.empty() ? "height_map"
                      : !o.ids.empty()       ? "ids"
                                             : "moments";
    if (!s.pits)
      throw SceneError(fmt::format(
          "{}:{}: outputs.{}: the scene has no [normal_map.pits] table to generate it from",
          job.source, line(key), key));
    if (o.normalMap.empty())
      throw SceneError(fmt::format("{}:{}: outputs.{} needs outputs.normal_map as well", job.source,
                                   line(key), key));
    normalMap = out("normal_map", o.normalMap);
    // The keys the scene gave, as flags of the pits table (a preset fills the others).
    std::vector<std::string> args = {"pits", "--quiet"};
    const auto& table = scene::pitsTable();
    for (const auto& param : table.params()) {
      if (!s.pits->given.count(param.info.name)) continue;
      const scene::Scalar v = param.get(s.pits->params);
      if (param.info.kind == scene::ParamKind::Flag) {
        if (std::get<bool>(v)) args.push_back(param.info.flag());
      } else {
        args.push_back(param.info.flag() + "=" + scene::detail::toText(v));
      }
    }
    args.insert(args.end(), {"-o", normalMap.string()});
    std::vector<fs::path> outputs = {normalMap};
    for (auto [k, rel, flag] :
         {std::tuple{"height_map", &o.heightMap, "--height"}, std::tuple{"ids", &o.ids, "--ids"},
          std::tuple{"moments", &o.moments, "--moments"}})
      if (!rel->empty()) {
        outputs.push_back(out(k, *rel));
        args.push_back(flag);
        args.push_back(outputs.back().string());
      }
    plan.add({"pits", joinArgs(args), {}, outputs, [args] {
                runStage("pits", args);
                return std::vector<fs::path>{};
              }});
  }

  // lut: the tables of the material, content mdf and warp.
  fs::path lutMdf, lutWarp;
  if (!o.lut.empty()) {
    lutMdf = out("lut", o.lut);
    std::vector<std::string> args = {"lut",
                                     "--quiet",
                                     "--variant=" + s.lut.variant,
                                     "--ex=" + num(s.ex),
                                     "--ey=" + num(s.ey),
                                     "--delta-res=" + std::to_string(s.lut.deltaRes),
                                     "--h-res=" + std::to_string(s.lut.hRes),
                                     "--compression=" + s.lut.compression,
                                     "-o",
                                     lutMdf.string()};
    if (s.lut.half) args.push_back("--half");
    plan.add({"lut", joinArgs(args), {}, {lutMdf}, [args] {
                runStage("lut", args);
                return std::vector<fs::path>{};
              }});
  }
  if (!o.lutWarp.empty()) {
    lutWarp = out("lut_warp", o.lutWarp);
    std::vector<std::string> args = {"lut",
                                     "--quiet",
                                     "--content=warp",
                                     "--delta-res=" + std::to_string(s.lut.deltaRes),
                                     "--h-res=" + std::to_string(s.lut.hRes),
                                     "--compression=" + s.lut.compression,
                                     "-o",
                                     lutWarp.string()};
    if (s.lut.half) args.push_back("--half");
    plan.add({"lut-warp", joinArgs(args), {}, {lutWarp}, [args] {
                runStage("lut-warp", args);
                return std::vector<fs::path>{};
              }});
  }

  // preview: the contact sheet, the per-technique images beside it, the cost table.
  if (!o.preview.empty() || !o.costTable.empty()) {
    if (o.preview.empty())
      throw SceneError(
          fmt::format("{}:{}: outputs.cost_table comes with the preview: give outputs.preview too",
                      job.source, line("cost_table")));
    const fs::path sheet = out("preview", o.preview);
    std::vector<std::string> args = {"preview"};
    for (const auto& a : sceneArgs(job)) args.push_back(a);
    args.insert(args.end(), {"--quiet", "--json", "-o", sheet.string()});
    std::vector<fs::path> inputs;
    const bool pitsFromStage = !normalMap.empty() && s.pits;
    if (pitsFromStage) {
      args.insert(args.end(), {"--normal-map", normalMap.string()});
      inputs.push_back(normalMap);
    } else if (!s.normalMapFile.empty()) {
      inputs.push_back(s.normalMapFile);
    }
    const auto& t = s.techniques;
    const bool all = t.empty();
    const bool usesLutMdf = all || std::count(t.begin(), t.end(), "lut-mdf");
    const bool usesLutWarp = all || std::count(t.begin(), t.end(), "lut-warp");
    if (usesLutMdf && !lutMdf.empty()) {
      args.insert(args.end(), {"--lut-mdf-file", lutMdf.string()});
      inputs.push_back(lutMdf);
    } else if (usesLutMdf && !s.lutMdfFile.empty()) {
      inputs.push_back(s.lutMdfFile);
    }
    if (usesLutWarp && !lutWarp.empty()) {
      args.insert(args.end(), {"--lut-warp-file", lutWarp.string()});
      inputs.push_back(lutWarp);
    } else if (usesLutWarp && !s.lutWarpFile.empty()) {
      inputs.push_back(s.lutWarpFile);
    }
    if (!s.environmentFile.empty()) inputs.push_back(s.environmentFile);
    const fs::path cost = o.costTable.empty() ? fs::path() : out("cost_table", o.costTable);
    if (cost.empty()) args.push_back("--frames=0");
    std::vector<fs::path> outputs = {sheet};
    if (!cost.empty()) outputs.push_back(cost);
    // [lut] matters to the preview only when it bakes a table in place from it.
    const bool lutInPlace = (usesLutMdf && lutMdf.empty() && s.lutMdfFile.empty()) ||
                            (usesLutWarp && lutWarp.empty() && s.lutWarpFile.empty());
    const std::string params =
        joinArgs(args) + "\n" + canonicalScene(job, pitsFromStage, !lutInPlace);
    plan.add({"preview", params, inputs, outputs, [args, cost] {
                const std::string json = runStage("preview", args);
                std::vector<fs::path> written;
                // The per-technique images the preview lists in its JSON.
                const std::regex file("\"(exr|png)\":\"([^\"]+)\"");
                for (auto it = std::sregex_iterator(json.begin(), json.end(), file);
                     it != std::sregex_iterator(); ++it)
                  written.emplace_back((*it)[2].str());
                if (!cost.empty()) render::writeTextAtomically(cost, json);
                return written;
              }});
  }

  // reference: the Embree ground truth of the scene's real micro-geometry (plane scenes).
  if (!o.reference.empty()) {
    const fs::path ref = out("reference", o.reference);
    if (ref.extension() != ".exr")
      throw SceneError(fmt::format("{}:{}: outputs.reference = \"{}\": the reference is an .exr",
                                   job.source, line("reference"), o.reference));
    fs::path variance = ref;
    variance.replace_extension(".variance.exr");
    std::vector<std::string> args = {"reference"};
    for (const auto& a : sceneArgs(job)) args.push_back(a);
    args.insert(args.end(), {"--quiet", "-o", ref.string(), "--variance", variance.string()});
    std::vector<fs::path> inputs;
    if (!s.environmentFile.empty()) inputs.push_back(s.environmentFile);
    plan.add({"reference",
              joinArgs(args) + "\n" + canonicalScene(job, false, true),
              inputs,
              {ref, variance},
              [args] {
                runStage("reference", args);
                return std::vector<fs::path>{};
              }});
  }

  // report: every technique against the reference, into its own directory.
  if (!o.report.empty()) {
    const fs::path dir = out("report", o.report);
    std::vector<std::string> args = {"report"};
    for (const auto& a : sceneArgs(job)) args.push_back(a);
    args.insert(args.end(), {"--quiet", "-o", dir.string()});
    std::vector<fs::path> inputs;
    if (!s.environmentFile.empty()) inputs.push_back(s.environmentFile);
    plan.add({"report",
              joinArgs(args) + "\n" + canonicalScene(job, false, false),
              inputs,
              {dir / "report.md"},
              [args, dir] {
                runStage("report", args);
                std::vector<fs::path> written;  // every file the report wrote, its cache included
                for (const auto& e : fs::recursive_directory_iterator(dir))
                  if (e.is_regular_file()) written.push_back(e.path());
                return written;
              }});
  }
}

// Removes the temporaries of writers that were killed (SIGKILL leaves them): hidden files
// named .<stem>.tmp<pid>-<n><ext> whose process is gone.
void removeStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::regex tmp(R"(\..*\.tmp(\d+)-\d+(\.[A-Za-z0-9]+)?)");
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || !std::regex_match(name, m, tmp)) continue;
    const pid_t pid = pid_t(std::stol(m[1].str()));
    if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
}

std::string makeEscape(const fs::path& p) {
  std::string s;
  for (char c : p.string()) {
    if (c == ' ' || c == '#' || c == '\\') s += '\\';
    if (c == '$') s += '$';
    s += c;
  }
  return s;
}

SceneJob loadJob(const std::string& source, const std::string& outDir) {
  SceneJob job;
  if (source.empty()) {
    job.source = "built-in default scene";
    job.scene = builtinScene("default");
    job.outputs = defaultOutputs();
    job.dir = fs::absolute(outDir.empty() ? job.outputs.dir : outDir).lexically_normal();
    return job;
  }
  job.source = source;
  job.file = fs::absolute(source);
  job.scene = loadScene(job.file);
  if (!job.scene.outputs)
    throw SceneError(
        source + ": the scene has no [outputs] table: nothing to bake (see `man mdfbake`, bake)");
  job.outputs = *job.scene.outputs;
  job.dir = outDir.empty() ? (job.file.parent_path() / job.outputs.dir).lexically_normal()
                           : fs::absolute(outDir).lexically_normal();
  return job;
}

int bakeOne(const BakeOptions& o, const std::string& source) {
  const SceneJob job = loadJob(source, o.outDir);
  bake::Plan plan(job.dir / ".mdfbake-state.toml");
  try {
    buildPlan(plan, job, o.allowOutside);
    plan.order();  // cycles are scene errors, reported before anything runs
    for (const fs::path& in : plan.externalInputs())
      if (std::error_code ec; !fs::exists(in, ec))
        throw SceneError(fmt::format("{}: input file {} does not exist", job.source, in.string()));
  } catch (const std::invalid_argument& e) {
    throw SceneError(job.source + ": " + e.what());
  }
  const fs::path manifest = job.dir / "manifest.json";
  if (!o.depfile.empty()) checkOutputPath("--depfile", o.depfile);

  if (o.dryRun) {
    std::string json;
    for (const auto& [stage, d] : plan.decide(o.force)) {
      std::string outs;
      for (const auto& p : stage->outputs)
        outs += (outs.empty() ? "" : ", ") + p.lexically_relative(job.dir).string();
      if (o.common.json)
        json += fmt::format("{}{{\"stage\":{},\"run\":{},\"why\":{}}}", json.empty() ? "" : ",",
                            jsonString(stage->id), d.run ? "true" : "false", jsonString(d.why));
      else
        std::cout << fmt::format("{}: {} {} ({}) -> {}\n", job.source, stage->id,
                                 d.run ? "would run" : "would skip", d.why, outs);
    }
    if (o.common.json)
      std::cout << fmt::format("{{\"scene\":{},\"plan\":[{}]}}\n", jsonString(job.source), json);
    return kExitOk;
  }

  removeStaleTemporaries(job.dir);
  const auto reports = plan.execute(
      o.force, [] { return interrupted(); },
      [&](const bake::StageReport& r) {
        if (o.common.quiet || o.common.json) return;
        if (!r.ok)
          std::fprintf(stderr, "mdfbake bake: %s: stage %s failed: %s\n", job.source.c_str(),
                       r.id.c_str(), (r.error.empty() ? r.decision.why : r.error).c_str());
        else if (r.decision.run)
          std::fprintf(stderr, "mdfbake bake: %s: %s ran (%s, %.2f s)\n", job.source.c_str(),
                       r.id.c_str(), r.decision.why.c_str(), r.seconds);
        else
          std::fprintf(stderr, "mdfbake bake: %s: %s skipped (%s)\n", job.source.c_str(),
                       r.id.c_str(), r.decision.why.c_str());
      });
  bool ok = true;
  std::string stagesJson;
  for (const auto& r : reports) {
    ok = ok && r.ok;
    if (!r.ok && (o.common.quiet || o.common.json))
      std::fprintf(stderr, "mdfbake bake: %s: stage %s failed: %s\n", job.source.c_str(),
                   r.id.c_str(), (r.error.empty() ? r.decision.why : r.error).c_str());
    stagesJson += fmt::format(
        "{}{{\"stage\":{},\"ran\":{},\"ok\":{},\"why\":{},\"seconds\":{:.3f}}}",
        stagesJson.empty() ? "" : ",", jsonString(r.id), r.decision.run ? "true" : "false",
        r.ok ? "true" : "false", jsonString(r.error.empty() ? r.decision.why : r.error), r.seconds);
  }

  if (interrupted()) {
    std::fprintf(stderr,
                 "mdfbake bake: %s: interrupted; the outputs of the stages that did not finish are "
                 "as before\n",
                 job.source.c_str());
    return kExitInterrupted;
  }
  // The manifest: every output with its hash and the stage that wrote it.
  std::string files;
  for (const auto& [path, hash] : plan.recordedOutputs())
    files += fmt::format("{}{{\"path\":{},\"stage\":{},\"xxh3_128\":{}}}", files.empty() ? "" : ",",
                         jsonString(path.lexically_relative(job.dir).string()),
                         jsonString(hash.first), jsonString(hash.second));
  const std::string manifestText =
      fmt::format("{{\"scene\":{},\"outputDir\":{},\"outputs\":[{}]}}\n", jsonString(job.source),
                  jsonString(job.dir.string()), files);
  render::writeTextAtomically(manifest, manifestText);
  if (!o.depfile.empty()) {
    std::string dep = makeEscape(manifest) + ":";
    if (!job.file.empty()) dep += " " + makeEscape(job.file);
    for (const fs::path& in : plan.externalInputs()) dep += " " + makeEscape(in);
    render::writeTextAtomically(o.depfile, dep + "\n");
  }
  if (o.common.json)
    std::cout << fmt::format("{{\"scene\":{},\"ok\":{},\"manifest\":{},\"stages\":[{}]}}\n",
                             jsonString(job.source), ok ? "true" : "false",
                             jsonString(manifest.string()), stagesJson);
  return ok ? kExitOk : kExitFailure;
}

// Several scenes: one child process per scene (`mdfbake bake SCENE ...`), at most --jobs
// at a time, so that one scene's failure or crash leaves the others running.
int bakeMany(const BakeOptions& o) {
  std::vector<std::string> base = {"bake"};
  if (o.force) base.push_back("--force");
  if (o.dryRun) base.push_back("--dry-run");
  if (o.common.quiet) base.push_back("--quiet");
  if (o.common.json) base.push_back("--json");
  if (o.allowOutside) base.push_back("--allow-outside");
  if (o.common.threads) base.push_back("--threads=" + std::to_string(o.common.threads));
  size_t next = 0;
  int running = 0, failed = 0, worst = kExitOk;
  std::map<pid_t, std::string> children;
  auto reap = [&] {
    int status = 0;
    const pid_t pid = ::wait(&status);
    if (pid <= 0) return;
    --running;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : kExitFailure;
    if (code != kExitOk) {
      ++failed;
      worst = std::max(worst, code == kExitUsage ? kExitUsage : code);
      if (!WIFEXITED(status))
        std::fprintf(stderr, "mdfbake bake: %s: the bake was killed by signal %d\n",
                     children[pid].c_str(), WTERMSIG(status));
    }
  };
  while (next < o.scenes.size() || running > 0) {
    if (next < o.scenes.size() && running < o.jobs && !interrupted()) {
      std::vector<std::string> args = {"/proc/self/exe"};
      args.insert(args.end(), base.begin(), base.end());
      args.push_back(o.scenes[next]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      pid_t pid = 0;
      if (::posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ) != 0)
        throw std::runtime_error("cannot start a process for " + o.scenes[next]);
      children[pid] = o.scenes[next];
      ++running;
      ++next;
    } else {
      reap();
      if (interrupted() && next < o.scenes.size()) next = o.scenes.size();
    }
  }
  if (failed)
    std::fprintf(stderr, "mdfbake bake: %d of %zu scenes failed\n", failed, o.scenes.size());
  return worst;
}

int runBake(const BakeOptions& o) {
  if (o.scenes.size() > 1) {
    if (!o.depfile.empty())
      throw UsageError("--depfile: give one scene per bake to write a depfile");
    if (!o.outDir.empty())
      throw UsageError("--out-dir: give one scene per bake to redirect its outputs");
    return bakeMany(o);
  }
  ThreadLimit limit(o.common.threads);
  return bakeOne(o, o.scenes.empty() ? std::string() : o.scenes.front());
}

}  // namespace

Command registerBake(CLI::App& root) {
  auto o = std::make_shared<BakeOptions>();
  CLI::App* cmd = root.add_subcommand("bake",
                                      "The main job: bake what each scene file's [outputs] table "
                                      "asks for (normal maps, LUTs, previews, cost "
                                      "table), running only the stages whose parameters or inputs "
                                      "changed. With no file: the built-in default "
                                      "scene into out/.");
  cmd->add_option("scenes", o->scenes, "scene files (TOML) with an [outputs] table");
  addCommonOptions(*cmd, o->common, kThreads | kQuiet | kJson, "");
  cmd->add_flag("--force", o->force, "run every stage, changed or not");
  cmd->add_flag("--dry-run", o->dryRun,
                "print the plan, and why each stage would run or be skipped; write nothing");
  cmd->add_option("--depfile", o->depfile,
                  "write a Make/Ninja depfile of the inputs read (one scene only)");
  cmd->add_flag("--allow-outside", o->allowOutside, "let outputs leave the output directory");
  cmd->add_option("--jobs", o->jobs, "scenes baked in parallel (one process each)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--out-dir", o->outDir,
                  "write into this directory instead of [outputs] dir (one scene only)");
  return {cmd, [o] { return runBake(*o); }};
}

}  // namespace cli
