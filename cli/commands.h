// The subcommands of mdfbake. Each registers its options on the root app (declared once:
// the same declaration drives parsing and --help) and returns what runs it.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;  // returns the exit status
};

Command registerEval(CLI::App& root);
Command registerLut(CLI::App& root);
Command registerReference(CLI::App& root);
Command registerPits(CLI::App& root);
Command registerPreview(CLI::App& root);

}  // namespace cli
