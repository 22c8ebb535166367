// The bake engine: a scene's [outputs] table turned into a plan of stages (bake/plan.h),
// each stage one of the typed stage functions (bake/pits.h, lut.h, preview.h,
// reference.h, report.h), run in dependency order when its key changed; then the
// manifest and the depfile. `mdfbake bake` is a thin shell over it.
//
// Paths: every output is resolved (symlinks included) and checked before any stage
// runs: inside the output directory unless allowed (the directory itself, --out-dir or
// [outputs] dir, may be anywhere), unique across the explicit and the
// implicit outputs (a preview's per-technique images, the manifest, the state file, the
// depfile), never a file the bake reads. State, manifest and depfile name files relative
// to the output directory (the depfile's target as the build system names it), so a scene
// copied with its output directory rebakes nothing.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bake/plan.h"
#include "bake/stage.h"
#include "scene/scene.h"

namespace bake {

struct BakeJob {
  std::string source;  // the scene file as given, or "built-in default"
  fs::path sceneFile;  // absolute; empty for the built-in scene
  scene::Scene scene;
  scene::SceneOutputs outputs;
  fs::path dir;  // the output directory, absolute and lexically normal
};

// The scene file (empty: the built-in default scene, its [outputs] into out/ under the
// working directory) and where to write (empty: the scene's [outputs] dir). Throws
// scene::SceneError, or InputError when the scene has no [outputs] table.
BakeJob loadJob(const std::string& source, const fs::path& outDir = {});

struct BakeSettings {
  bool force = false;
  bool allowOutside = false;  // [outputs] paths may leave the output directory
  fs::path depfile;           // empty: none; relative to the working directory
  std::string depfileTarget;  // empty: the manifest's path relative to the working directory
  // A build system's action: no state, lock or log (every stage runs), and a manifest that
  // names the scene by its file name and content hash and hashes no output that differs
  // from run to run (PlannedOutput::deterministic), so that two bakes of one scene into any
  // two directories give the same bytes.
  bool hermetic = false;
};

// One file the bake will write: a stage's output, the manifest, the state or the depfile.
struct PlannedOutput {
  fs::path path;              // relative to the output directory (may start with ".." if allowed)
  std::string stage;          // "pits", ..., or "bake" for the manifest, state and depfile
  std::string key;            // the [outputs] key that names it ("" for implicit ones)
  bool directory = false;     // a directory the stage fills (outputs.report), not a file
  bool deterministic = true;  // false: holds timings (the cost table, the report's verdict)
};

struct StageLinks;  // what one stage hands the stages after it (engine_stages.cpp)

// A job with its plan, checked: every input exists and every output path is allowed.
class Bake {
 public:
  // Throws InputError (or scene::SceneError, scene::ParamError) naming the scene key and
  // the path of a problem; nothing is written.
  Bake(BakeJob job, BakeSettings settings);

  const BakeJob& job() const { return job_; }
  Plan& plan() { return plan_; }
  // Every output, known before any stage runs: the same list the stages write by
  // (outputsOf of each request) and the bake's own files.
  const std::vector<PlannedOutput>& outputs() const { return outputs_; }
  // Every file the bake reads, absolute: the scene file, then the stages' inputs that no
  // stage writes (maps, tables, meshes with their buffers, environments).
  std::vector<fs::path> inputs() const;
  fs::path manifestPath() const { return job_.dir / "manifest.json"; }

  // Runs the plan through `runner` (a FunctionRunner runs the real stages), then writes
  // the manifest (and the depfile) unless interrupted. The reports are in plan order.
  std::vector<StageReport> run(Runner& runner,
                               const std::function<Progress&(const Stage&)>& progressFor,
                               const std::function<void(const StageReport&)>& onStage = {});

  // The manifest's text: the plan's recorded outputs and whether each stage's are whole;
  // no time, so identical inputs give identical bytes (hermetic: the scene by file name and
  // hash, the outputs that hold timings without their hash).
  std::string manifest(const std::vector<StageReport>& reports) const;
  // The run's log (.mdfbake/log.json): each stage, whether it ran, why, its seconds.
  std::string log(const std::vector<StageReport>& reports) const;
  // The depfile's text: "target: scene inputs...", paths relative to the working directory.
  std::string depfile() const;

 private:
  // The stages the scene asks for, each with its outputs checked (engine_stages.cpp).
  void addStages();
  void addPitsStage(StageLinks& links);
  void addExportStage(StageLinks& links);
  void addLutStages(StageLinks& links);
  void addPreviewStage(StageLinks& links);
  void addReferenceStage(StageLinks& links);
  void addShaderStage();
  void addReportStage(StageLinks& links);
  void addMeshInputs(StageLinks& links, std::vector<fs::path>& inputs) const;
  fs::path rel(const fs::path& p) const;  // relative to the output directory
  std::vector<fs::path> relAll(const std::vector<fs::path>& ps) const;
  int line(const std::string& outputKey) const;  // of outputs.<key> in the scene file
  // An [outputs] path resolved against the output directory and checked (inside it
  // unless allowed); recorded among outputs(). Throws InputError naming the key.
  fs::path checkedOutput(const std::string& key, const std::string& rel, const std::string& stage);
  // The same for a file a stage writes beside its named output (absolute path).
  void checkedImplicitOutput(const fs::path& path, const std::string& stage);
  void checkAll();
  // Removes the temporaries of this bake's outputs that a killed bake left (their
  // process is gone), by the file layer's exact naming of each output's temporary.
  void removeStaleTemporaries() const;

  BakeJob job_;
  BakeSettings settings_;
  DiskFileSystem files_;
  Plan plan_;
  std::vector<PlannedOutput> outputs_;
};

// An exclusive lock on an output directory (flock on DIR/.mdfbake/lock), held for the
// life of the object. Throws std::runtime_error saying which process holds it when
// another bake writes into the same directory.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

// A path for a Makefile rule: spaces, '#', '\\' and ':' escaped, '$' doubled.
std::string makeEscape(const std::string& path);

}  // namespace bake
