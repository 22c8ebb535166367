#include "bake/engine.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "bake/assets.h"
#include "bake/overrides.h"
#include "files/atomic_file.h"

namespace bake {

namespace {

// The bake's own files, in one hidden folder of the output directory; the manifest is a
// deliverable beside the outputs and holds no time.
constexpr const char* kOwnDir = ".mdfbake";
constexpr const char* kStateFile = ".mdfbake/state.json";
constexpr const char* kLockFile = ".mdfbake/lock";
constexpr const char* kLogFile = ".mdfbake/log.json";  // what ran, why, in how many seconds
constexpr const char* kManifestFile = "manifest.json";

// JSON text that is valid whatever bytes a path holds (non-UTF-8 replaced by U+FFFD).
std::string dumpJson(const nlohmann::json& j) {
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// `p` with its symlinks resolved as far as it exists (the rest appended).
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : r;
}

bool inside(const fs::path& p, const fs::path& dir) {
  const fs::path r = p.lexically_relative(dir);
  return !r.empty() && *r.begin() != ".." && !r.is_absolute();
}

}  // namespace

BakeJob loadJob(const std::string& source, const fs::path& outDir) {
  BakeJob job;
  if (source.empty()) {
    job.source = "built-in default";
    job.scene = scene::builtinScene("default");
  } else {
    job.source = source;
    job.sceneFile = fs::absolute(source).lexically_normal();
    job.scene = scene::loadScene(job.sceneFile, &stageTableChecks());
  }
  if (!job.scene.outputs)
    throw InputError(source +
                     ": the scene has no [outputs] table: nothing to bake (man mdfbake, "
                     "SCENE FILES, [outputs])");
  job.outputs = *job.scene.outputs;
  const fs::path base = job.sceneFile.empty() ? fs::current_path() : job.sceneFile.parent_path();
  job.dir = outDir.empty() ? (base / job.outputs.dir).lexically_normal()
                           : fs::absolute(outDir).lexically_normal();
  return job;
}

Bake::Bake(BakeJob job, BakeSettings settings)
    : job_(std::move(job)),
      settings_(std::move(settings)),
      files_(job_.dir),
      plan_(files_, settings_.hermetic ? fs::path() : fs::path(kStateFile)) {
  try {
    addStages();
  } catch (const std::invalid_argument& e) {  // the plan's: two stages writing one file
    throw InputError(job_.source + ": " + e.what());
  }
  checkAll();
}

void Bake::removeStaleTemporaries() const {
  // The file layer names the temporary of D/S.E ".S.tmp<pid>-<n>.E", and the link that
  // keeps its previous file during a set's commit ".S.old<pid>-<n>.E"
  // (render/atomic_file.h): such a file whose process is gone was left by a killed bake
  // of the same output.
  std::map<fs::path, std::vector<std::pair<std::string, std::string>>> byDir;
  for (const PlannedOutput& o : outputs_) {
    const fs::path p = job_.dir / o.path;
    for (const char* kind : {".tmp", ".old"})
      byDir[p.parent_path()].emplace_back("." + p.stem().string() + kind, p.extension().string());
  }
  for (const auto& [dir, names] : byDir) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      for (const auto& [prefix, ext] : names) {
        if (name.size() <= prefix.size() + ext.size() || name.rfind(prefix, 0) != 0 ||
            name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
          continue;
        const std::string mid =
            name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
        const auto dash = mid.find('-');
        if (dash == std::string::npos || dash == 0 || dash + 1 == mid.size() ||
            mid.find_first_not_of("0123456789-") != std::string::npos ||
            mid.find('-', dash + 1) != std::string::npos)
          continue;
        long pid = 0;  // a name whose digits are no pid (too many) is not ours
        const auto [end, err] = std::from_chars(mid.data(), mid.data() + dash, pid);
        if (err != std::errc() || end != mid.data() + dash || pid <= 0 || pid_t(pid) != pid)
          continue;
        if (pid != ::getpid() && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH &&
            e.is_regular_file(ec))
          fs::remove(e.path(), ec);
      }
    }
  }
}

fs::path Bake::checkedOutput(const std::string& key, const std::string& rel,
                             const std::string& stage) {
  const int line = job_.scene.at("outputs." + key).line;
  const fs::path p = (job_.dir / rel).lexically_normal();
  if (!settings_.allowOutside && !inside(resolved(p), resolved(job_.dir)))
    throw InputError(fmt::format(
        "{}:{}: outputs.{} = \"{}\" is outside the output directory {}{} (--allow-outside "
        "permits it)",
        job_.source, line, key, rel, job_.dir.string(),
        resolved(p) != p ? " (through a symbolic link)" : ""));
  outputs_.push_back({p.lexically_relative(job_.dir), stage, key});
  return p;
}

void Bake::checkedImplicitOutput(const fs::path& path, const std::string& stage) {
  const fs::path p = path.lexically_normal();
  if (!settings_.allowOutside && !inside(resolved(p), resolved(job_.dir)))
    throw InputError(
        fmt::format("{}: {} (written by {}) is outside the output directory {} "
                    "(--allow-outside permits it)",
                    job_.source, p.string(), stage, job_.dir.string()));
  outputs_.push_back({p.lexically_relative(job_.dir), stage, ""});
}

void Bake::checkAll() {
  const auto where = [&](const PlannedOutput& o) {
    const int line = job_.scene.at("outputs." + o.key).line;
    return o.key.empty() ? fmt::format("{} (written by {})", o.path.string(), o.stage)
                         : fmt::format("{}:{}: outputs.{}", job_.source, line, o.key);
  };
  // The output directory itself is named explicitly (--out-dir, or [outputs] dir, absolute
  // or relative to the scene file, "../build/a" included) and may be anywhere; what the
  // scene implies (its [outputs] paths, a stage's files beside them) stays inside it.
  const size_t own = outputs_.size();
  outputs_.push_back({kManifestFile, "bake", ""});
  if (!settings_.hermetic)
    for (const char* f : {kStateFile, kLockFile, kLogFile}) outputs_.push_back({f, "bake", ""});
  if (!settings_.depfile.empty())
    outputs_.push_back(
        {fs::absolute(settings_.depfile).lexically_normal().lexically_relative(job_.dir), "bake",
         ""});
  // The bake's own files are written in place (the lock) or describe the others (state,
  // manifest, depfile): each is a regular file or absent, never a link to follow.
  if (struct stat st{}; ::lstat((job_.dir / kOwnDir).c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    throw InputError(
        fmt::format("{}: {} is not a directory: the bake keeps its own files there; "
                    "remove it",
                    job_.source, (job_.dir / kOwnDir).lexically_normal().string()));
  for (auto o = outputs_.begin() + std::ptrdiff_t(own); o != outputs_.end(); ++o) {
    struct stat st {};
    const fs::path p = job_.dir / o->path;
    if (::lstat(p.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
      throw InputError(
          fmt::format("{}: {} is {}, not a regular file: the bake writes its own "
                      "files only as regular files; remove it",
                      job_.source, p.lexically_normal().string(),
                      S_ISLNK(st.st_mode)   ? "a symbolic link"
                      : S_ISDIR(st.st_mode) ? "a directory"
                                            : "a special file"));
  }
  // Unique after resolving, and never a file the bake reads.
  std::map<fs::path, const PlannedOutput*> seen;
  for (const PlannedOutput& o : outputs_) {
    const fs::path r = resolved(job_.dir / o.path);
    if (const auto it = seen.find(r); it != seen.end())
      throw InputError(
          fmt::format("{} and {} name the same file {}", where(*it->second), where(o), r.string()));
    seen[r] = &o;
  }
  // Never a file the bake reads: every file the scene names (read by this bake's stages
  // or not), the stages' inputs and the scene itself, told apart by path after resolving
  // links and by device and inode (a hard link is the same file).
  struct Read {
    fs::path path;
    std::string what;
  };
  std::vector<Read> reads;
  for (const scene::SceneInput& in : job_.scene.inputs)
    reads.push_back(
        {in.path.lexically_normal(), fmt::format("{}:{}: {}", job_.source, in.line, in.key)});
  for (const fs::path& p : plan_.externalInputs())
    reads.push_back({(job_.dir / p).lexically_normal(), "a stage"});
  if (!job_.sceneFile.empty()) reads.push_back({job_.sceneFile, "the scene file"});
  std::map<std::pair<dev_t, ino_t>, const PlannedOutput*> seenIds;
  for (const PlannedOutput& o : outputs_) {
    struct stat st {};
    if (::stat((job_.dir / o.path).c_str(), &st) == 0) seenIds[{st.st_dev, st.st_ino}] = &o;
  }
  for (const Read& in : reads) {
    const PlannedOutput* hit = nullptr;
    if (const auto it = seen.find(resolved(in.path)); it != seen.end()) hit = it->second;
    struct stat st {};
    if (!hit && ::stat(in.path.c_str(), &st) == 0)
      if (const auto it = seenIds.find({st.st_dev, st.st_ino}); it != seenIds.end())
        hit = it->second;
    if (hit)
      throw InputError(
          fmt::format("{} names {}, which {} names as an input: a bake never "
                      "overwrites what it reads; give the output another name",
                      where(*hit), in.path.string(), in.what));
  }
  for (const fs::path& p : plan_.externalInputs())  // normal first: the dir may not exist yet
    if (const fs::path in = (job_.dir / p).lexically_normal(); !fs::is_regular_file(in))
      throw InputError(fmt::format("{}: input file {} does not exist or is not a regular file",
                                   job_.source, in.string()));
  try {
    plan_.order();  // a cycle is a scene error, found before anything runs
  } catch (const std::invalid_argument& e) {
    throw InputError(job_.source + ": " + e.what());
  }
}

std::vector<StageReport> Bake::run(Runner& runner,
                                   const std::function<Progress&(const Stage&)>& progressFor,
                                   const std::function<void(const StageReport&)>& onStage) {
  removeStaleTemporaries();
  // The contents of every scene input that a stage about to run reads (pixels, a mesh, a
  // table's header), checked before the first stage writes anything.
  std::set<fs::path> read;
  for (const auto& [stage, decision] : plan_.decide(settings_.force))
    if (decision.run)
      for (const fs::path& p : stage->inputs) read.insert((job_.dir / p).lexically_normal());
  for (const scene::SceneInput& in : job_.scene.inputs)
    if (read.count(in.path.lexically_normal())) checkSceneInput(job_.scene, in);
  // The stages name their files as the requests do (absolute); the plan, relative.
  class Relative final : public Runner {
   public:
    Relative(Runner& inner, const fs::path& dir) : inner_(inner), dir_(dir) {}
    StageResult run(const Stage& s, Progress& p) override {
      StageResult r = inner_.run(s, p);
      for (auto* list : {&r.wrote, &r.read})
        for (fs::path& f : *list)
          if (f.is_absolute()) f = f.lexically_normal().lexically_relative(dir_);
      return r;
    }

   private:
    Runner& inner_;
    const fs::path& dir_;
  } relative(runner, job_.dir);
  std::vector<StageReport> reports = plan_.execute(relative, settings_.force, progressFor, onStage);
  // The manifest goes into place after every stage's set, and describes what is on disk
  // now, interrupted or not: the stages that finished with their new outputs, the others
  // with their earlier ones. It and the depfile are written even after an interrupt.
  files_.write(kManifestFile, manifest(reports));
  if (!settings_.hermetic) files_.write(kLogFile, log(reports));
  if (!settings_.depfile.empty()) render::writeRecordAtomically(settings_.depfile, depfile());
  return reports;
}

std::string Bake::manifest(const std::vector<StageReport>& reports) const {
  std::set<fs::path> timed;
  for (const PlannedOutput& o : outputs_)
    if (!o.deterministic) timed.insert(o.path.lexically_normal());
  nlohmann::json outputs = nlohmann::json::array();
  for (const auto& [path, rec] : plan_.recordedOutputs()) {
    nlohmann::json o = {{"path", path.generic_string()}, {"stage", rec.first}};
    if (settings_.hermetic && timed.count(path.lexically_normal()))
      o["deterministic"] = false;
    else
      o["xxh3_128"] = rec.second;
    outputs.push_back(o);
  }
  nlohmann::json stages = nlohmann::json::array();
  for (const StageReport& r : reports) stages.push_back({{"stage", r.id}, {"ok", r.ok}});
  // Hermetic: no path outside the output directory, which is a build system's layout.
  const std::string scene = job_.sceneFile.empty() ? job_.source
                            : settings_.hermetic
                                ? job_.sceneFile.filename().generic_string()
                                : job_.sceneFile.lexically_relative(job_.dir).generic_string();
  nlohmann::json m = {{"format", "mdfbake-manifest"},
                      {"version", 1},
                      {"scene", scene},
                      {"outputs", outputs},
                      {"stages", stages}};
  if (settings_.hermetic && !job_.sceneFile.empty())
    m["scene_xxh3_128"] = files_.hash(job_.sceneFile);
  // The stretch of geometry.mesh's UVs, as the preview stage measured it (MATH.md section 14).
  for (const StageReport& r : reports)
    if (r.result.summary.contains("uv_stretch")) m["uv_stretch"] = r.result.summary["uv_stretch"];
  return dumpJson(m);
}

std::string Bake::log(const std::vector<StageReport>& reports) const {
  nlohmann::json stages = nlohmann::json::array();
  for (const StageReport& r : reports)
    stages.push_back({{"stage", r.id},
                      {"ran", r.decision.run && r.ok},
                      {"ok", r.ok},
                      {"why", r.ok ? r.decision.why : (r.error.empty() ? r.decision.why : r.error)},
                      {"seconds", r.seconds}});
  return dumpJson({{"format", "mdfbake-log"}, {"version", 1}, {"stages", stages}});
}

std::vector<fs::path> Bake::inputs() const {
  std::vector<fs::path> out;
  if (!job_.sceneFile.empty()) out.push_back(job_.sceneFile);
  for (const fs::path& p : plan_.externalInputs()) out.push_back((job_.dir / p).lexically_normal());
  return out;
}

std::string Bake::depfile() const {
  const fs::path cwd = fs::current_path();
  const auto rel = [&](const fs::path& p) {
    return p.lexically_normal().lexically_relative(cwd).generic_string();
  };
  std::string target =
      settings_.depfileTarget.empty() ? rel(manifestPath()) : settings_.depfileTarget;
  std::string dep = makeEscape(target) + ":";
  if (!job_.sceneFile.empty()) dep += " " + makeEscape(rel(job_.sceneFile));
  for (const fs::path& in : plan_.externalInputs()) dep += " " + makeEscape(rel(job_.dir / in));
  return dep + "\n";
}

std::string makeEscape(const std::string& path) {
  std::string s;
  for (char c : path) {
    if (c == ' ' || c == '#' || c == '\\' || c == ':') s += '\\';
    if (c == '$') s += '$';
    s += c;
  }
  return s;
}

DirectoryLock::DirectoryLock(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / kOwnDir, ec);
  const fs::path path = dir / kLockFile;
  // Not through a symbolic link, and only a regular file: the lock's pid is written in place.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot open{}: {}", path.string(),
                                         errno == ELOOP ? " (a symbolic link)" : "",
                                         std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format("{}: not a regular file", path.string()));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    // The holder writes its pid just after taking the lock: read until a live process is
    // named, for up to a second (a refused bake only; the message names it when it can).
    std::string holder;
    for (int tries = 0; tries < 200 && holder.empty(); ++tries) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      const long pid = n > 0 ? std::strtol(buf, nullptr, 10) : 0;
      if (pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM))
        holder = std::to_string(pid);
      else
        ::usleep(5000);
    }
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(fmt::format(
        "another bake is writing into {}{}: wait for it to finish, or bake into another "
        "directory",
        dir.string(), holder.empty() ? "" : fmt::format(" (process {})", holder)));
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
    // The pid is only for the message of a second bake; the lock holds without it.
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ < 0) return;
  if (::ftruncate(fd_, 0) != 0) {
    // A pid left behind names no live process after this one ends: readers check.
  }
  ::close(fd_);
}

}  // namespace bake
