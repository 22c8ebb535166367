// The incremental build engine behind `mdfbake bake`: a graph of stages, each with its
// parameters, the files it reads and the files it writes. A stage runs only when its
// key (a hash of its parameters, of the contents of its input files and of the keys of
// the stages it depends on) differs from the last bake's, when an output is missing or
// was changed since, or with --force. What ran is recorded after each stage, so an
// interrupted bake keeps the work done.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cli::bake {

namespace fs = std::filesystem;

// A 128-bit content hash (XXH3), printed as 32 hex digits.
std::string hashBytes(const std::string& bytes);
std::string hashFile(const fs::path& path);  // throws std::runtime_error naming the path

struct Stage {
  std::string id;      // unique in the plan: "pits", "lut", "preview", ...
  std::string params;  // canonical text of every parameter that affects the outputs
  std::vector<fs::path> inputs;   // files read (absolute); outputs of other stages allowed
  std::vector<fs::path> outputs;  // files written (absolute), known before running
  // Writes the outputs (atomically); returns the further files it wrote, whose names
  // are only known once it ran (e.g. the per-technique images of a preview). Throws on
  // failure.
  std::function<std::vector<fs::path>()> run;
};

struct Decision {
  bool run = false;
  std::string why;  // "parameters changed", "unchanged since the last bake", ...
};

struct StageReport {
  std::string id;
  Decision decision;
  bool ok = true;
  std::string error;
  double seconds = 0;
};

class Plan {
 public:
  // stateFile: where the keys of the last bake are kept (beside the outputs).
  explicit Plan(fs::path stateFile);

  // Throws std::invalid_argument for a duplicate id or an output written twice.
  void add(Stage stage);

  // Stages in dependency order (a stage after every stage whose outputs it reads).
  // Throws std::invalid_argument naming the stages of a cycle.
  std::vector<const Stage*> order() const;

  // What each stage would do, in order, without running anything. Reads the input
  // files (throws std::runtime_error naming a missing one).
  std::vector<std::pair<const Stage*, Decision>> decide(bool force) const;

  // Runs the stages that need it, in order. A failed stage is reported and its
  // dependents are not run (reported as skipped because of it); the others go on.
  // `cancelled` is polled between stages.
  std::vector<StageReport> execute(bool force, const std::function<bool()>& cancelled,
                                   const std::function<void(const StageReport&)>& onStage);

  // Every output with its content hash (after execute), and every input file read that
  // no stage of the plan produces (for depfiles).
  // Every output recorded for the plan's stages: path -> (stage id, hash).
  std::map<fs::path, std::pair<std::string, std::string>> recordedOutputs() const;
  std::vector<fs::path> externalInputs() const;
  const std::vector<Stage>& stages() const { return stages_; }

 private:
  struct Recorded {
    std::string key;
    std::map<std::string, std::string> outputs;  // path -> hash
  };
  std::string keyOf(const Stage& s, const std::map<std::string, std::string>& keys) const;
  const Stage* producerOf(const fs::path& p) const;
  Decision decideOne(const Stage& s, const std::string& key, bool force) const;
  void loadState();
  void saveState() const;

  fs::path stateFile_;
  std::vector<Stage> stages_;
  std::map<std::string, Recorded> state_;
};

}  // namespace cli::bake
