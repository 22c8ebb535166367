// The incremental plan behind `mdfbake bake`, after ninja's Builder: a graph of stages,
// each with its parameters, the files it reads and the files it writes. A stage runs only
// when its key (a hash of its parameters, of the contents of its input files and of the
// keys of the stages it depends on) differs from the last bake's, when an output is
// missing or was changed since, or when forced. What ran is recorded after each stage, so
// an interrupted bake keeps the work done.
//
// Every path is relative to the plan's root (the output directory), inputs outside it
// included ("../maps/n.png"), and keys hold contents, never paths outside the root: a
// scene copied with its output directory rebakes nothing. The plan reads and writes
// files only through a FileSystem and runs stages only through a Runner, so that it is
// tested in process with fakes (tests/bake/test_plan.cpp).
#pragma once

#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bake/stage.h"

namespace bake {

// A 128-bit content hash (XXH3), as 32 hex digits.
std::string hashBytes(std::string_view bytes);

struct FileStat {
  uint64_t size = 0;
  int64_t mtimeNs = 0;
  bool operator==(const FileStat&) const = default;
};

// The files the plan sees, by path relative to its root.
class FileSystem {
 public:
  virtual ~FileSystem() = default;
  // Size and modification time of a regular file; nullopt when there is none.
  virtual std::optional<FileStat> stat(const fs::path& path) const = 0;
  // The content hash (hashBytes of the contents); throws std::runtime_error naming the
  // file when it cannot be read.
  virtual std::string hash(const fs::path& path) const = 0;
  // The whole file; nullopt when it does not exist or cannot be read.
  virtual std::optional<std::string> read(const fs::path& path) const = 0;
  // Replaces the file atomically (render/atomic_file.h on disk), even after an interrupt:
  // the plan writes only its state and the manifest, which describe the files in place.
  virtual void write(const fs::path& path, const std::string& text) = 0;
};

// The real file system under `root`.
class DiskFileSystem final : public FileSystem {
 public:
  explicit DiskFileSystem(fs::path root) : root_(std::move(root)) {}
  std::optional<FileStat> stat(const fs::path& path) const override;
  std::string hash(const fs::path& path) const override;
  std::optional<std::string> read(const fs::path& path) const override;
  void write(const fs::path& path, const std::string& text) override;
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

struct Stage {
  std::string id;                 // unique in the plan: "pits", "lut", "preview", ...
  std::string params;             // canonical text of every parameter that affects the outputs
  std::vector<fs::path> inputs;   // files read; outputs of other stages allowed
  std::vector<fs::path> outputs;  // every file written, known before running
  std::function<StageResult(Progress&)> run;
};

// Runs one stage; FunctionRunner calls Stage::run, tests substitute fakes.
class Runner {
 public:
  virtual ~Runner() = default;
  virtual StageResult run(const Stage& stage, Progress& progress) = 0;
};

class FunctionRunner final : public Runner {
 public:
  StageResult run(const Stage& stage, Progress& progress) override { return stage.run(progress); }
};

struct Decision {
  bool run = false;
  std::string why;  // "parameters changed", "lut.exr is missing", "unchanged", ...
};

struct StageReport {
  std::string id;
  Decision decision;
  bool ok = true;
  bool interrupted = false;
  std::string error;  // the failure (ok false)
  // What the stage threw (ok false, not interrupted): bake::isInputError tells bad input
  // (exit 2) from a runtime failure (exit 1).
  std::exception_ptr failure;
  double seconds = 0;
  StageResult result;  // of a stage that ran
};

class Plan {
 public:
  // stateFile: where the keys of the last bake are kept, relative to the root. A state
  // file that cannot be read costs a full rebake and a note (notes()), never a failure.
  // Empty: no state is read or written, every stage runs (a hermetic bake).
  Plan(FileSystem& files, fs::path stateFile);

  // Throws std::invalid_argument for a duplicate id or an output written twice.
  void add(Stage stage);

  // Stages in dependency order (a stage after every stage whose outputs it reads, else in
  // the order added). Throws std::invalid_argument naming the stages of a cycle.
  std::vector<const Stage*> order() const;

  // What each stage would do, in order, without running anything. Throws
  // std::runtime_error naming a missing input that no stage writes.
  std::vector<std::pair<const Stage*, Decision>> decide(bool force);

  // Runs the stages that need it, in order, each through `runner` with the Progress that
  // progressFor gives it. A failed stage is reported and its dependents are not run; the
  // others go on. A stage that throws Interrupted ends the bake: it and the stages after
  // it are reported as interrupted. onStage is called after each stage.
  std::vector<StageReport> execute(Runner& runner, bool force,
                                   const std::function<Progress&(const Stage&)>& progressFor,
                                   const std::function<void(const StageReport&)>& onStage = {});

  // Every output recorded for the plan's stages: path -> (stage id, hash).
  std::map<fs::path, std::pair<std::string, std::string>> recordedOutputs() const;
  // Every input that no stage of the plan writes (for depfiles).
  std::vector<fs::path> externalInputs() const;
  const std::vector<Stage>& stages() const { return stages_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  struct FileRecord {
    std::string hash;
    FileStat stat;
  };
  struct Recorded {
    std::string key;
    std::string params;                         // hash of the parameters' text
    std::map<std::string, std::string> inputs;  // path -> content hash or producer's key
    std::map<std::string, FileRecord> outputs;  // path -> what was written
  };
  // The key of a stage and what it is made of (to say why it changed).
  struct Key {
    std::string key, params;
    std::map<std::string, std::string> inputs;
  };
  std::string hashOf(const fs::path& path);
  Key keyOf(const Stage& s, const std::map<std::string, std::string>& keys);
  const Stage* producerOf(const fs::path& p) const;
  Decision decideOne(const Stage& s, const Key& key, bool force);
  void loadState();
  void saveState();

  FileSystem& files_;
  fs::path stateFile_;
  std::vector<Stage> stages_;
  std::map<std::string, Recorded> state_;
  std::map<std::string, FileRecord> inputs_;  // hashes of external inputs, by stat
  std::vector<std::string> notes_;
  bool dirty_ = false;  // hashes or stats learnt that the state file does not hold yet
};

}  // namespace bake
