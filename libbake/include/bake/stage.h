// What every stage of the bake shares: the progress it reports into and the result it
// returns. A stage is one typed function, `StageResult runX(const XRequest&, Progress&)`
// (bake/pits.h, lut.h, preview.h, reference.h, report.h); the CLI subcommands and the
// bake engine (bake/engine.h) call the same functions.
#pragma once

#include <nlohmann/json.hpp>

#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "files/input_file.h"

namespace bake {

namespace fs = std::filesystem;

// Where a stage reports how far it is. update() is called from any thread with the share
// done in [0, 1] of the current step and returns false when the work is to stop (Ctrl-C);
// the stage then throws Interrupted. step() names the next step ("placing", "drawing").
class Progress {
 public:
  virtual ~Progress() = default;
  virtual void step(std::string_view name) = 0;
  virtual bool update(double fraction) = 0;
  virtual void note(std::string_view message) = 0;  // a line for the user (not --quiet)

  // Reports nothing and never cancels.
  static Progress& none();
};

// Bad input found by a stage (a value, a file it reads, an output path): the CLI exits
// with status 2. Nothing was written.
using InputError = render::InputError;

// Whether `e` is bad input, whichever layer found it: InputError, scene::SceneError,
// scene::ParamError or render::MeshFileError (a mesh file refused). Every command, and
// the bake for each stage, exits 2 for these and 1 for any other failure.
bool isInputError(const std::exception& e);
// The same for what a stage threw (StageReport::failure); false for none.
bool isInputError(const std::exception_ptr& e);

// The stage stopped because Progress::update returned false; nothing was written.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// Throws InputError naming `what` (an option or key) and the figure when `bytes` exceed
// half of this machine's memory.
void checkMemory(const std::string& what, double bytes);

// render::checkWritable as an InputError naming the option or key: a bad output path
// fails before anything is computed.
void checkOutputPath(const std::string& what, const fs::path& path);

struct StageResult {
  std::vector<fs::path> wrote;  // every file written, as the request named them
  std::vector<fs::path> read;   // every file read
  // What the stage measured, for --json and the manifest: counts, sizes, timings in
  // seconds. Never written into an output file (outputs are byte-identical across runs).
  nlohmann::json summary = nlohmann::json::object();
};

}  // namespace bake
