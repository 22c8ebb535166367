// mdfbake: bakes scratched and brushed metal materials (Kang 2010) for real-time
// rendering. This file only dispatches; each subcommand lives in cmd_<name>.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "scene/scene.h"

#ifndef MDFBAKE_VERSION
#define MDFBAKE_VERSION "unknown"
#endif

namespace cli {

std::vector<Command> registerAll(CLI::App& app) {
  return {cli::registerEval(app),    cli::registerLut(app),       cli::registerPits(app),
          cli::registerPreview(app), cli::registerReference(app), cli::registerReport(app),
          cli::registerExport(app),  cli::registerBake(app),      cli::registerEmit(app)};
}

namespace {

// Flags that were renamed so that one concept has one name in every subcommand: refused
// with the new name, never taken silently.
struct RenamedFlag {
  const char* command;  // nullptr: every subcommand
  const char* flag;
  const char* hint;
};
constexpr RenamedFlag kRenamedFlags[] = {
    {"preview", "--env", "--env was renamed --environment (scene: environment.file)"},
    {nullptr, "--env-intensity",
     "--env-intensity was renamed --environment-intensity (scene: environment.intensity)"},
    {"preview", "--normal-convention",
     "--normal-convention was renamed --convention (scene: normal_map.convention)"},
    {"preview", "--lut-res",
     "--lut-res was replaced by --delta-res and --h-res (scene: lut.delta_res, lut.h_res)"},
    {"reference", "--pits", "--pits was renamed --count (scene: normal_map.pits.count)"},
    {"lut", "--resolutions",
     "--resolutions was renamed --lut-resolutions (as report's; scene: report.lut_resolutions)"},
};

// The hint for a renamed flag among args (after the subcommand, before "--"), or nullptr.
const char* renamedFlag(const std::vector<std::string>& args) {
  for (size_t k = 2; k < args.size() && args[k] != "--"; ++k) {
    const std::string flag = args[k].substr(0, args[k].find('='));
    for (const RenamedFlag& r : kRenamedFlags)
      if (flag == r.flag && (!r.command || args[1] == r.command)) return r.hint;
  }
  return nullptr;
}

}  // namespace

int runCommandLine(const std::vector<std::string>& args) {
  CLI::App app{
      "mdfbake: bakes scratched and brushed metal materials for real-time rendering\n"
      "(Kang 2010: Ashikhmin-Shirley MDF deformed by normal-map perturbation)",
      "mdfbake"};
  app.set_version_flag("--version", MDFBAKE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<Command> commands = registerAll(app);
  std::string names;
  for (const Command& c : commands) {
    c.app->set_version_flag("--version", MDFBAKE_VERSION);
    names += (names.empty() ? "" : ", ") + c.app->get_name();
  }
  const auto known = [&](const std::string& name) {
    return std::any_of(commands.begin(), commands.end(),
                       [&](const Command& c) { return c.app->get_name() == name; });
  };
  const auto unknown = [&](const std::string& name) {
    std::fprintf(stderr, "mdfbake: unknown command '%s'; the commands are %s (mdfbake --help)\n",
                 name.c_str(), names.c_str());
    return kExitUsage;
  };

  // `mdfbake help [command]` prints the help as --help does; the first word, when not an
  // option, must name a command.
  if (args.size() >= 2 && args[1] == "help") {
    if (args.size() > 3) {
      std::fprintf(stderr, "mdfbake help: give at most one command\n");
      return kExitUsage;
    }
    if (args.size() == 2) {
      std::cout << app.help();
      return kExitOk;
    }
    if (!known(args[2])) return unknown(args[2]);
    std::cout << app.get_subcommand(args[2])->help("mdfbake");
    return kExitOk;
  }
  if (args.size() < 2) {
    std::fprintf(stderr, "mdfbake: give a command: %s (mdfbake help COMMAND)\n", names.c_str());
    return kExitUsage;
  }
  if (!args[1].empty() && args[1][0] != '-' && !known(args[1])) return unknown(args[1]);
  if (const char* hint = renamedFlag(args)) {
    std::fprintf(stderr, "mdfbake %s: %s\n", args[1].c_str(), hint);
    return kExitUsage;
  }

  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  for (Command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      installInterruptHandler();
      if (!c.ownsLimits) applyEnvironmentLimits();
      const int status = c.run();
      return status == kExitInterrupted && interruptSignal() ? 128 + interruptSignal() : status;
    } catch (const UsageError& e) {
      printLines(c.app->get_name(), e.what());
      return kExitUsage;
    } catch (const scene::ParamError& e) {
      printLines(c.app->get_name(), e.what());
      return kExitUsage;
    } catch (const render::InputError& e) {  // scene, file and stage input errors alike
      printLines(c.app->get_name(), e.what());
      return kExitUsage;
    } catch (const bake::Interrupted&) {
      std::fprintf(stderr, "mdfbake %s: interrupted; nothing written\n", c.app->get_name().c_str());
      return interruptSignal() ? 128 + interruptSignal() : kExitInterrupted;
    } catch (const std::exception& e) {
      printLines(c.app->get_name(), e.what());
      return interruptSignal() ? 128 + interruptSignal() : kExitFailure;
    }
  }
  return kExitUsage;
}

}  // namespace cli

// Standard output's errors (a full disk, a closed pipe or descriptor) surface when it is
// flushed: a command whose output was lost exits 1, not 0.
int main(int argc, char** argv) {
  int status = cli::runCommandLine(std::vector<std::string>(argv, argv + argc));
  errno = 0;
  std::cout.flush();  // std::cout is synchronised with stdio: this flushes stdout
  int err = errno;
  const bool failed = std::fflush(stdout) != 0 || std::ferror(stdout) != 0 || !std::cout;
  if (errno != 0) err = errno;
  if (failed) {
    std::fprintf(stderr, "mdfbake: cannot write standard output: %s\n",
                 err ? std::strerror(err) : "write error");
    if (status == cli::kExitOk) status = cli::kExitFailure;
  }
  return status;
}
