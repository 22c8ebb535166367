// mdfbake: bakes scratched and brushed metal materials (Kang 2010) for real-time
// rendering. This file only dispatches; each subcommand lives in cmd_<name>.cpp.
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <vector>

#include "commands.h"
#include "common.h"

#ifndef MDFBAKE_VERSION
#define MDFBAKE_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"mdfbake: bakes scratched and brushed metal materials for real-time rendering\n"
               "(Kang 2010: Ashikhmin-Shirley MDF deformed by normal-map perturbation)",
               "mdfbake"};
  app.set_version_flag("--version", MDFBAKE_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<cli::Command> commands = {cli::registerEval(app), cli::registerLut(app), cli::registerPits(app),
                                        cli::registerPreview(app), cli::registerReference(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? cli::kExitOk : cli::kExitUsage;
  }

  for (cli::Command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      cli::installInterruptHandler();
      return c.run();
    } catch (const cli::UsageError& e) {
      std::fprintf(stderr, "mdfbake %s: %s\n", c.app->get_name().c_str(), e.what());
      return cli::kExitUsage;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mdfbake %s: %s\n", c.app->get_name().c_str(), e.what());
      return cli::kExitFailure;
    }
  }
  return cli::kExitUsage;
}
