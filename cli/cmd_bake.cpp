// mdfbake bake: the main job, a thin shell over the bake engine (bake/engine.h): options,
// a progress line per stage (bake_progress.h), the result as text or JSON. Several scenes bake in
// child processes (--jobs at a time), so that one scene's failure or crash leaves the others
// running; the children die and are interrupted with their parent.
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <thread>

#include "bake/engine.h"
#include "bake_progress.h"
#include "commands.h"
#include "common.h"

extern char** environ;

namespace cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kParentEnv = "MDFBAKE_BAKE_PARENT";

struct BakeOptions {
  CommonOptions common;
  std::vector<std::string> scenes;
  bool force = false;
  bool dryRun = false;
  bool progress = false;  // stage lines on a pipe too
  std::string depfile, depfileTarget;
  bool allowOutside = false;
  int jobs = 1;
  std::string outDir;  // overrides [outputs] dir
  bool listInputs = false, listOutputs = false;
  bool hermetic = false;
  // The limits otherwise read from MDFBAKE_MAX_* (common.h, applyEnvironmentLimits).
  std::string maxImagePixels, maxImageChannels, maxMeshBytes;
};

// "max-mesh-bytes" for MDFBAKE_MAX_MESH_BYTES: the flag of a knob.
std::string flagOf(std::string_view var) {
  std::string f(var.substr(8));
  for (char& c : f) c = c == '_' ? '-' : char(std::tolower(static_cast<unsigned char>(c)));
  return f;
}

// The environment knobs the flags give, each by the variable its one reader parses.
const std::pair<const char*, std::string BakeOptions::*> kKnobs[] = {
    {"MDFBAKE_MAX_IMAGE_PIXELS", &BakeOptions::maxImagePixels},
    {"MDFBAKE_MAX_IMAGE_CHANNELS", &BakeOptions::maxImageChannels},
    {"MDFBAKE_MAX_MESH_BYTES", &BakeOptions::maxMeshBytes}};

std::string dump(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// The result of one scene for --json; a scene that failed before any stage ran has an
// error and no stages.
nlohmann::json sceneJson(const std::string& source) {
  return {{"scene", source.empty() ? "built-in default" : source}};
}

// A scene file's errors or warnings for --json: {file, line, key, message}, the file as
// the user named it.
nlohmann::json diagnosticsJson(const std::vector<scene::Diagnostic>& all,
                               const std::string& given) {
  nlohmann::json out = nlohmann::json::array();
  for (const scene::Diagnostic& d : all)
    out.push_back({{"file", asGiven(d.loc.file, given)},
                   {"line", d.loc.line},
                   {"key", d.loc.key},
                   {"message", d.message}});
  return out;
}

// The line that ends every bake on standard error, as ninja's: "mdfbake bake: s.toml: 3
// stages ran, 1 up to date, 0 failed, 4.2 s", or "... no work to do" when every stage was
// up to date.
std::string summaryLine(const std::string& name, const std::vector<bake::StageReport>& reports,
                        std::chrono::steady_clock::time_point start) {
  int ran = 0, upToDate = 0, failed = 0;
  for (const auto& r : reports) {
    if (!r.ok)
      ++failed;
    else if (r.decision.run)
      ++ran;
    else
      ++upToDate;
  }
  if (ran == 0 && failed == 0) return fmt::format("mdfbake bake: {}: no work to do", name);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fmt::format("mdfbake bake: {}: {} stage{} ran, {} up to date, {} failed, {:.1f} s", name,
                     ran, ran == 1 ? "" : "s", upToDate, failed, seconds);
}

// --list-inputs, --list-outputs: what the bake of one scene reads and writes, from its
// plan (bake::Bake::inputs, outputs), running nothing. Paths relative to the working
// directory, as the depfile's; --json adds each output's name in the output directory.
int listOne(const BakeOptions& o, const std::string& source) {
  bake::BakeJob job = bake::loadJob(source, o.outDir);
  const bake::Bake engine(std::move(job),
                          {false, o.allowOutside, o.depfile, o.depfileTarget, o.hermetic});
  const fs::path cwd = fs::current_path();
  const auto rel = [&](const fs::path& p) {
    return p.lexically_normal().lexically_relative(cwd).generic_string();
  };
  nlohmann::json inputs = nlohmann::json::array(), outputs = nlohmann::json::array();
  for (const fs::path& p : engine.inputs()) inputs.push_back(rel(p));
  for (const bake::PlannedOutput& p : engine.outputs()) {
    if (p.directory) continue;
    outputs.push_back({{"path", rel(engine.job().dir / p.path)},
                       {"name", p.path.lexically_normal().generic_string()},
                       {"stage", p.stage},
                       {"deterministic", p.deterministic}});
  }
  if (o.common.json) {
    nlohmann::json j = sceneJson(source);
    j["dir"] = rel(engine.job().dir);
    if (o.listInputs) j["inputs"] = inputs;
    if (o.listOutputs) j["outputs"] = outputs;
    std::cout << dump(j) << "\n";
  } else if (o.listInputs) {
    for (const auto& p : inputs) std::cout << p.get<std::string>() << "\n";
  } else {
    for (const auto& p : outputs) std::cout << p["path"].get<std::string>() << "\n";
  }
  return kExitOk;
}

int bakeOne(const BakeOptions& o, const std::string& source) {
  const bool lines = !o.common.quiet && !o.common.json && (o.progress || ::isatty(STDERR_FILENO));
  nlohmann::json result = sceneJson(source);
  try {
    bake::BakeJob job = bake::loadJob(source, o.outDir);
    const std::string name = job.source;
    const std::vector<scene::Diagnostic> warnings = scene::sceneWarnings(job.scene);
    result["warnings"] = diagnosticsJson(warnings, source);
    if (!o.common.json)  // --quiet too: a warning is not a note
      for (const scene::Diagnostic& w : warnings)
        printLines("bake", scene::Diagnostic{w.loc, "warning: " + w.message}.str(), source);
    bake::Bake engine(std::move(job),
                      {o.force, o.allowOutside, o.depfile, o.depfileTarget, o.hermetic});
    for (const std::string& note : engine.plan().notes())
      if (!o.common.quiet)
        std::fprintf(stderr, "mdfbake bake: %s: %s\n", name.c_str(), note.c_str());

    if (o.dryRun) {
      nlohmann::json plan = nlohmann::json::array();
      for (const auto& [stage, d] : engine.plan().decide(o.force)) {
        std::string outs;
        for (const auto& p : stage->outputs)
          outs += (outs.empty() ? "" : ", ") + p.generic_string();
        plan.push_back({{"stage", stage->id}, {"run", d.run}, {"why", d.why}});
        if (!o.common.json)
          std::cout << fmt::format("{}: {} {} ({}) -> {}\n", name, stage->id,
                                   d.run ? "would run" : "would skip", d.why, outs);
      }
      if (!o.common.quiet) {
        const size_t wouldRun = std::count_if(
            plan.begin(), plan.end(), [](const nlohmann::json& p) { return bool(p["run"]); });
        std::fprintf(stderr, "mdfbake bake: %s: dry run: %zu of %zu stages would run\n",
                     name.c_str(), wouldRun, plan.size());
      }
      result["plan"] = plan;
      result["ok"] = true;
      if (o.common.json) std::cout << dump(result) << "\n";
      return kExitOk;
    }

    const auto start = std::chrono::steady_clock::now();
    // A hermetic bake is one build-system action in a directory of its own: no lock file.
    std::optional<bake::DirectoryLock> lock;
    if (!o.hermetic) lock.emplace(engine.job().dir);
    // A bar on a terminal; records for a --jobs parent that draws them; else nothing.
    const BakeProgress::Mode mode = std::getenv(kProgressRecordsEnv) && std::getenv(kParentEnv)
                                        ? BakeProgress::Mode::Records
                                    : lines && ::isatty(STDERR_FILENO) ? BakeProgress::Mode::Bar
                                                                       : BakeProgress::Mode::Silent;
    std::unique_ptr<BakeProgress> bar;
    bake::FunctionRunner runner;
    const auto reports = engine.run(
        runner,
        [&](const bake::Stage& s) -> bake::Progress& {
          bar.reset();
          bar =
              std::make_unique<BakeProgress>(fmt::format("bake: {}: {}", name, s.id), mode, !lines);
          return *bar;
        },
        [&](const bake::StageReport& r) {
          if (bar) bar->finish();
          // The UVs' stretch warning (MATH.md section 14) is shown off a terminal too, where
          // the stages' notes are not.
          if (!lines && !o.common.quiet && !o.common.json && r.ok && r.decision.run &&
              r.result.summary.contains("uv_stretch") &&
              r.result.summary["uv_stretch"].contains("warning"))
            std::fprintf(stderr, "mdfbake bake: %s: %s: %s\n", name.c_str(), r.id.c_str(),
                         r.result.summary["uv_stretch"]["warning"].get<std::string>().c_str());
          if (!r.ok && !r.interrupted)
            std::fprintf(stderr, "mdfbake bake: %s: stage %s failed: %s\n", name.c_str(),
                         r.id.c_str(), (r.error.empty() ? r.decision.why : r.error).c_str());
          else if (lines && r.ok && r.decision.run)
            std::fprintf(stderr, "mdfbake bake: %s: %s ran (%s, %.2f s)\n", name.c_str(),
                         r.id.c_str(), r.decision.why.c_str(), r.seconds);
          else if (lines && r.ok)
            std::fprintf(stderr, "mdfbake bake: %s: %s skipped (%s)\n", name.c_str(), r.id.c_str(),
                         r.decision.why.c_str());
        });
    bool ok = true, stopped = false;
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& r : reports) {
      ok = ok && r.ok;
      stopped = stopped || r.interrupted;
      nlohmann::json s = {
          {"stage", r.id},
          {"ran", r.decision.run && r.ok},
          {"ok", r.ok},
          {"why", r.ok ? r.decision.why : (r.error.empty() ? r.decision.why : r.error)},
          {"seconds", r.seconds}};
      if (r.ok && r.decision.run) s["summary"] = r.result.summary;
      stages.push_back(s);
    }
    result["ok"] = ok;
    result["manifest"] = engine.manifestPath().string();
    result["stages"] = stages;
    if (o.common.json) std::cout << dump(result) << "\n";
    if (stopped || interrupted()) {
      std::fprintf(stderr,
                   "mdfbake bake: %s: interrupted; the stages that did not finish kept their "
                   "earlier outputs (manifest.json lists what is there)\n",
                   name.c_str());
      if (!o.common.quiet) std::fprintf(stderr, "%s\n", summaryLine(name, reports, start).c_str());
      return kExitInterrupted;
    }
    if (!o.common.quiet) std::fprintf(stderr, "%s\n", summaryLine(name, reports, start).c_str());
    // A stage that refused its input (a mesh, a map, a value) gives 2, as its command does.
    const bool badInput = std::any_of(reports.begin(), reports.end(),
                                      [](const auto& r) { return bake::isInputError(r.failure); });
    return ok ? kExitOk : badInput ? kExitUsage : kExitFailure;
  } catch (const std::exception& e) {
    // --json reports the failed scene too, with its message; the status says which kind.
    const bool usage = bake::isInputError(e) || dynamic_cast<const UsageError*>(&e);
    if (!o.common.json && !usage) throw;
    const std::string message = oneLocation(e.what(), source);
    if (o.common.json) {
      result["ok"] = false;
      result["error"] = message;
      if (const auto* se = dynamic_cast<const scene::SceneError*>(&e);
          se && !se->diagnostics.empty()) {
        result["errors"] = diagnosticsJson(se->diagnostics, source);
        result["errorCount"] = se->total;
      }
      std::cout << dump(result) << "\n";
    }
    printLines("bake", message, source);
    return usage ? kExitUsage : kExitFailure;
  }
}

// A child bake of bakeMany: dies with its parent (the parent-death signal, checked
// against a parent that died before it was set). It runs in a process group of its own,
// outside the terminal's foreground group: its lines on standard error must not stop it
// (SIGTTOU with `stty tostop`).
// The parent starts it with SIGINT, SIGTERM and SIGHUP blocked, so that one passed on
// before its handlers were installed waits for them instead of ending it at once.
void bindToParent() {
  const char* parent = std::getenv(kParentEnv);
  if (!parent) return;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (std::to_string(::getppid()) != parent) std::_Exit(kExitInterrupted);
  ::signal(SIGTTOU, SIG_IGN);
  sigset_t interrupts;
  sigemptyset(&interrupts);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&interrupts, sig);
  ::sigprocmask(SIG_UNBLOCK, &interrupts, nullptr);
}

// Several scenes: one child process per scene (`mdfbake bake SCENE ...`), at most --jobs
// at a time. Each child's standard output is collected and printed in the order of the
// scenes, so --json gives one line a scene. An interrupt is passed on to the children,
// once: they run in process groups of their own, so that Ctrl-C on a terminal (sent to
// the foreground group) reaches only this process, and a child is not sent it twice (a
// second signal ends a bake at once, before its state and manifest are written).
int bakeMany(const BakeOptions& o) {
  std::vector<std::string> base = {"bake"};
  if (o.force) base.push_back("--force");
  if (o.dryRun) base.push_back("--dry-run");
  if (o.common.quiet) base.push_back("--quiet");
  if (o.common.json) base.push_back("--json");
  if (o.progress) base.push_back("--progress");
  if (o.allowOutside) base.push_back("--allow-outside");
  if (o.hermetic) base.push_back("--hermetic");
  for (const auto& [var, member] : kKnobs)
    if (!(o.*member).empty()) base.push_back("--" + flagOf(var) + "=" + o.*member);
  if (o.common.threads) base.push_back("--threads=" + std::to_string(o.common.threads));
  ::setenv(kParentEnv, std::to_string(::getpid()).c_str(), 1);
  // On a terminal the children's standard error comes here: their progress records make
  // one combined line, their other lines are printed above it.
  std::optional<JobsStatus> status;
  if (!o.common.quiet && !o.common.json && ::isatty(STDERR_FILENO)) {
    status.emplace(o.scenes.size());
    ::setenv(kProgressRecordsEnv, "1", 1);
    if (!o.progress) base.push_back("--progress");
  }
  const auto say = [&](const std::string& line) {
    if (status)
      status->print(line);
    else
      std::fprintf(stderr, "%s\n", line.c_str());
  };

  struct Child {
    size_t scene;
    int out;       // read end of its standard output; -1 once closed
    int err = -1;  // read end of its standard error when drawn here; -1 once closed
  };
  std::map<pid_t, Child> children;
  std::vector<std::string> outputs(o.scenes.size());
  std::vector<int> exitStatus(o.scenes.size(), -1);
  size_t next = 0;
  bool forwarded = false;
  while (next < o.scenes.size() || !children.empty()) {
    if (next < o.scenes.size() && int(children.size()) < o.jobs && !interrupted()) {
      int fds[2], errFds[2] = {-1, -1};
      if (::pipe2(fds, O_CLOEXEC) != 0 || (status && ::pipe2(errFds, O_CLOEXEC) != 0))
        throw std::runtime_error("cannot create a pipe");
      std::vector<std::string> args = {"/proc/self/exe"};
      args.insert(args.end(), base.begin(), base.end());
      args.push_back("--");
      args.push_back(o.scenes[next]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
      if (status) posix_spawn_file_actions_adddup2(&actions, errFds[1], STDERR_FILENO);
      posix_spawnattr_t attributes;
      posix_spawnattr_init(&attributes);
      posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
      posix_spawnattr_setpgroup(&attributes, 0);  // a group of its own
      // Interrupts wait until its handlers are installed (bindToParent).
      sigset_t interrupts;
      sigemptyset(&interrupts);
      for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&interrupts, sig);
      posix_spawnattr_setsigmask(&attributes, &interrupts);
      pid_t pid = 0;
      const int err =
          ::posix_spawn(&pid, "/proc/self/exe", &actions, &attributes, argv.data(), environ);
      posix_spawnattr_destroy(&attributes);
      posix_spawn_file_actions_destroy(&actions);
      ::close(fds[1]);
      if (status) ::close(errFds[1]);
      if (err != 0) {
        ::close(fds[0]);
        if (status) ::close(errFds[0]);
        throw std::runtime_error("cannot start a process for " + o.scenes[next]);
      }
      children[pid] = {next, fds[0], errFds[0]};
      if (status) status->feed(next, o.scenes[next], "");
      ++next;
      continue;
    }
    if (interrupted() && !forwarded) {
      const int sig = interruptSignal() ? interruptSignal() : SIGINT;
      for (const auto& [pid, c] : children) ::kill(pid, sig);
      forwarded = true;
    }
    // Drain the children's output, then reap the ones that ended.
    std::vector<pollfd> fds;
    for (const auto& [pid, c] : children)
      for (int fd : {c.out, c.err})
        if (fd >= 0) fds.push_back({fd, POLLIN, 0});
    if (!fds.empty())
      ::poll(fds.data(), fds.size(), 50);
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (auto& [pid, c] : children)
      for (int* fd : {&c.out, &c.err}) {
        if (*fd < 0) continue;
        for (const pollfd& f : fds)
          if (f.fd == *fd && (f.revents & (POLLIN | POLLHUP))) {
            char buf[4096];
            const ssize_t n = ::read(*fd, buf, sizeof buf);
            if (n > 0 && fd == &c.out) outputs[c.scene].append(buf, size_t(n));
            if (n > 0 && fd == &c.err)
              status->feed(c.scene, o.scenes[c.scene], std::string_view(buf, size_t(n)));
            if (n == 0 || (n < 0 && errno != EINTR)) {
              ::close(*fd);
              *fd = -1;
            }
            break;
          }
      }
    for (auto it = children.begin(); it != children.end();) {
      int st = 0;
      if (it->second.out >= 0 || it->second.err >= 0 ||
          ::waitpid(it->first, &st, WNOHANG) != it->first) {
        ++it;
        continue;
      }
      const size_t k = it->second.scene;
      exitStatus[k] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      if (status) status->done(k);
      if (!WIFEXITED(st))
        say(fmt::format("mdfbake bake: {}: the bake was killed by signal {}", o.scenes[k],
                        WTERMSIG(st)));
      it = children.erase(it);
    }
  }
  status.reset();  // the combined line cleared
  int failed = 0, worst = kExitOk;
  for (size_t k = 0; k < o.scenes.size(); ++k) {
    std::string out = outputs[k];
    if (o.common.json && out.empty()) {
      // The child printed nothing (killed, or never started): say so in its line.
      nlohmann::json j = sceneJson(o.scenes[k]);
      j["ok"] = false;
      j["error"] = exitStatus[k] < 0 ? "not started: interrupted"
                                     : fmt::format("the bake ended with status {}", exitStatus[k]);
      out = dump(j) + "\n";
    }
    std::cout << out;
    if (exitStatus[k] != kExitOk) {
      ++failed;
      worst = std::max(worst, exitStatus[k] < 0 ? kExitInterrupted : exitStatus[k]);
    }
  }
  if (failed)
    std::fprintf(stderr, "mdfbake bake: %d of %zu scenes failed\n", failed, o.scenes.size());
  return interrupted() ? kExitInterrupted : worst;
}

// The limits: from the flags, else (unless hermetic) from the environment. A hermetic bake
// removes every MDFBAKE_* variable first, so that no reader below sees one.
void applyLimits(const BakeOptions& o) {
  if (o.hermetic) {
    std::vector<std::string> names;
    for (char** e = environ; *e; ++e)
      if (std::string_view v(*e); v.rfind("MDFBAKE_", 0) == 0)
        names.emplace_back(v.substr(0, v.find('=')));
    for (const std::string& n : names) ::unsetenv(n.c_str());
  }
  for (const auto& [var, member] : kKnobs)
    if (!(o.*member).empty()) ::setenv(var, (o.*member).c_str(), 1);
  try {
    applyEnvironmentLimits();
  } catch (const UsageError& e) {
    // A value the flag gave is named as the flag: --max-mesh-bytes "x": expected ....
    const std::string m = e.what();
    for (const auto& [var, member] : kKnobs) {
      const std::string head = fmt::format("environment variable {}=\"{}\": ", var, o.*member);
      if (!(o.*member).empty() && m.rfind(head, 0) == 0)
        throw UsageError(fmt::format("--{} \"{}\": {}", flagOf(var), o.*member,
                                     m.substr(head.size(), m.find("; unset") - head.size())));
    }
    throw;
  }
}

int runBake(const BakeOptions& o) {
  bindToParent();
  applyLimits(o);
  if (o.listInputs && o.listOutputs && !o.common.json)
    throw UsageError("--list-inputs, --list-outputs: give one, or both with --json");
  if (o.listInputs || o.listOutputs) {
    if (o.scenes.size() > 1 && !o.outDir.empty())
      throw UsageError("--out-dir: give one scene per bake to redirect its outputs");
    // Planning runs nothing: every scene in this process, in order.
    int worst = kExitOk;
    for (const std::string& s : o.scenes.empty() ? std::vector<std::string>{""} : o.scenes) {
      try {
        worst = std::max(worst, listOne(o, s));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "mdfbake bake: %s\n", oneLocation(e.what(), s).c_str());
        worst = std::max(worst, int(bake::isInputError(e) ? kExitUsage : kExitFailure));
      }
    }
    return worst;
  }
  if (o.scenes.size() > 1) {
    if (!o.depfile.empty())
      throw UsageError("--depfile: give one scene per bake to write a depfile");
    if (!o.outDir.empty())
      throw UsageError("--out-dir: give one scene per bake to redirect its outputs");
    if (!o.dryRun) return bakeMany(o);
    // Planning runs nothing: every scene in this process, in order.
    int worst = kExitOk;
    for (const std::string& s : o.scenes) {
      int status;
      try {
        status = bakeOne(o, s);
      } catch (const std::exception& e) {
        printLines("bake", e.what(), s);
        status = bake::isInputError(e) ? kExitUsage : kExitFailure;
      }
      worst = std::max(worst, status);
    }
    return worst;
  }
  ThreadLimit limit(o.common.threads);
  return bakeOne(o, o.scenes.empty() ? std::string() : o.scenes.front());
}

}  // namespace

Command registerBake(CLI::App& root) {
  auto o = std::make_shared<BakeOptions>();
  CLI::App* cmd = root.add_subcommand(
      "bake",
      "The main job: bake what each scene file's [outputs] table asks for (normal maps, LUTs, "
      "previews, cost table, reference, report), running only the stages whose parameters or "
      "inputs changed. With no file: the built-in default scene into out/.");
  cmd->add_option("scenes", o->scenes, "scene files (TOML) with an [outputs] table");
  addCommonOptions(*cmd, o->common, kThreads | kQuiet | kJson, "");
  cmd->add_flag("--force", o->force, "run every stage, changed or not");
  cmd->add_flag("--dry-run", o->dryRun,
                "print the plan, and why each stage would run or be skipped; write nothing");
  cmd->add_flag("--progress", o->progress,
                "a line per stage on standard error even when it is not a terminal");
  cmd->add_option("--depfile", o->depfile,
                  "write a Make/Ninja depfile of the files read (one scene only)");
  cmd->add_option("--depfile-target", o->depfileTarget,
                  "the depfile's target as the build system names it (default: the manifest's "
                  "path relative to the working directory)");
  cmd->add_flag("--allow-outside", o->allowOutside,
                "let [outputs] paths leave the output directory (the directory itself, -o or "
                "[outputs] dir, may be anywhere without it)");
  cmd->add_option("-j,--jobs", o->jobs,
                  "scenes baked in parallel (one process each; on a terminal one combined "
                  "[done/total] progress line)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--out-dir", o->outDir,
                  "write into this directory instead of [outputs] dir (one scene only)");
  cmd->add_flag("--list-inputs", o->listInputs,
                "print the files the bake reads (the scene, maps, tables, meshes), one a line, "
                "relative to the working directory; run nothing, write nothing");
  cmd->add_flag("--list-outputs", o->listOutputs,
                "print every file the bake writes (derived names included), one a line, "
                "relative to the working directory; run nothing, write nothing (--json: with "
                "each file's stage, its name in the output directory and whether it is "
                "deterministic)");
  cmd->add_flag("--hermetic", o->hermetic,
                "bake as one build-system action: no lock, state or log file, every stage "
                "runs, no MDFBAKE_* variable read (the --max-* flags give the limits), a "
                "manifest with no path outside the output directory");
  cmd->add_option("--max-image-pixels", o->maxImagePixels,
                  "the limit on an input image's pixels, N or WxH (as MDFBAKE_MAX_IMAGE_PIXELS)");
  cmd->add_option("--max-image-channels", o->maxImageChannels,
                  "the limit on an input image's channels (as MDFBAKE_MAX_IMAGE_CHANNELS)");
  cmd->add_option("--max-mesh-bytes", o->maxMeshBytes,
                  "the limit on a mesh file's bytes, its buffers included (as "
                  "MDFBAKE_MAX_MESH_BYTES)");
  return {cmd, [o] { return runBake(*o); }, true};
}

}  // namespace cli
