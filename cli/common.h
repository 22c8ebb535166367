// What every subcommand shares: the option names, the material options, errors and
// their exit statuses, the progress bar and number formatting.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "bake/stage.h"
#include "mdf/brdf.h"

namespace cli {

// Exit statuses, documented in man/mdfbake.1 (EXIT STATUS).
enum ExitStatus : int {
  kExitOk = 0,
  kExitFailure = 1,  // runtime failure: a file could not be written, a GL error, ...
  kExitUsage = 2,    // bad usage or bad input; nothing was written
  kExitInterrupted = 130,
};

// Bad usage or input: reported as "mdfbake <cmd>: <message>", exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Options that keep one name in every subcommand.
struct CommonOptions {
  std::filesystem::path output;
  int threads = 0;  // 0: all cores
  bool quiet = false;
  bool json = false;
  uint64_t seed = 1;
};

enum CommonFlags : unsigned {
  kOutput = 1u << 0,
  kThreads = 1u << 1,
  kQuiet = 1u << 2,
  kJson = 1u << 3,
  kSeed = 1u << 4,
};
void addCommonOptions(CLI::App& cmd, CommonOptions& o, unsigned which,
                      const std::string& outputHelp);

// The material: lobe exponents, MDF variant, F0 from a metal preset or given.
struct MaterialOptions {
  double ex = 200, ey = 10;  // Kang 2010, figure 2 (b)
  std::string variant = "mdf";
  std::string metal = "aluminium";
  std::string f0;  // "r,g,b" or one value; overrides --metal

  mdf::Variant parsedVariant() const;
  mdf::Vec3<double> parsedF0() const;
  template <class T>
  mdf::Material<T> material() const {
    const mdf::Vec3<double> f = parsedF0();
    return {parsedVariant(), {T(ex), T(ey)}, mdf::Vec3<T>(T(f.x), T(f.y), T(f.z))};
  }
};
void addMaterialOptions(CLI::App& cmd, MaterialOptions& m, bool withFresnel);

// Validators that reject NaN (CLI::Range lets NaN through).
CLI::Validator finiteRange(double lo, double hi);

// Applies --threads for the rest of the process (TBB's global limit).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  Impl* impl_;
};

// Set by SIGINT, SIGTERM or SIGHUP; long work polls it (Progress::update) and stops.
// A second signal, or 3 s without stopping, removes this process's temporaries
// (render::removeTemporariesNow) and exits 128 + the first signal (130, 143, 129).
bool interrupted();
// The first of those signals received, 0 when none: the exit status is 128 + it.
int interruptSignal();
void installInterruptHandler();

// The environment's knobs (MDFBAKE_MAX_IMAGE_PIXELS, MDFBAKE_MAX_IMAGE_CHANNELS,
// MDFBAKE_MAX_MESH_BYTES; man/mdfbake.1, INPUT LIMITS) parsed as strictly as flags and put
// in force; throws UsageError naming the variable and what it takes.
void applyEnvironmentLimits();

// A progress bar with its ETA on standard error, drawn only when it is a terminal and not
// --quiet: what the stages report into (bake/stage.h). `label` begins with the command's
// name ("preview", "bake: s.toml: pits"): the bar and every note are prefixed with
// "mdfbake <label>" (a note: with the label given, not the step). update() is thread-safe and
// returns false once Ctrl-C was pressed (cancel); step() ends the bar and starts the next one under
// "label: step"; note() prints "mdfbake <label>: message" unless quiet.
class Progress final : public ::bake::Progress {
 public:
  Progress(std::string label, bool quiet);
  ~Progress() override;
  void step(std::string_view name) override;
  bool update(double fraction) override;
  void note(std::string_view message) override;
  void finish();

 private:
  std::string base_, label_;
  bool quiet_, enabled_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  int lastPercent_ = -1;
};

// An error message with no path printed twice: "a.png: a.png: not a PNG" loses the
// repeat, and, for the file `given` (a scene named on the command line, may be empty), its
// absolute form is written as given ("s.toml: /abs/s.toml:4: ..." and "/abs/s.toml:4: ..."
// are "s.toml:4: ...").
std::string oneLocation(std::string message, const std::string& given = "");

// Prints a message of one or more lines (a scene file's errors) on standard error, each
// line through oneLocation and after "mdfbake <command>: ".
void printLines(const std::string& command, const std::string& message,
                const std::string& given = "");

// A file as the user named it: `given` where `file` is its absolute form, else `file`.
std::string asGiven(const std::string& file, const std::string& given);

// Shortest text that reads back to the same float / double.
std::string formatNumber(double v);
std::string formatNumber(float v);

// The stages' checks, for the CLI's own options (bad input: exit status 2).
using bake::checkMemory;
using bake::checkOutputPath;

}  // namespace cli
