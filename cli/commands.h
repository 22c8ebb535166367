// The subcommands of mdfbake. Each registers its options on the root app (declared once:
// the same declaration drives parsing and --help) and returns what runs it.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;  // returns the exit status
  // The command applies the environment's limits itself (applyEnvironmentLimits), after
  // its own flags; else main does before run.
  bool ownsLimits = false;
};

// Every subcommand registered on `app` (main.cpp), and the whole command line run in
// this process: args[0] is the program name (main.cpp).
std::vector<Command> registerAll(CLI::App& app);
int runCommandLine(const std::vector<std::string>& args);

Command registerBake(CLI::App& root);
Command registerEmit(CLI::App& root);
Command registerEval(CLI::App& root);
Command registerExport(CLI::App& root);
Command registerLut(CLI::App& root);
Command registerReference(CLI::App& root);
Command registerReport(CLI::App& root);
Command registerPits(CLI::App& root);
Command registerPreview(CLI::App& root);

}  // namespace cli
