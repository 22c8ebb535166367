#include "bake/plan.h"

#include <sys/stat.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "files/atomic_file.h"

namespace bake {

namespace {

std::string hex128(XXH128_hash_t h) {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return buf;
}

constexpr int kStateVersion = 1;

}  // namespace

std::string hashBytes(std::string_view bytes) {
  return hex128(XXH3_128bits(bytes.data(), bytes.size()));
}

// --- DiskFileSystem --------------------------------------------------------------------

// Paths are joined lexically ("out/../maps/n.png" is "maps/n.png"), so that an input
// beside a directory that does not exist yet is found.
std::optional<FileStat> DiskFileSystem::stat(const fs::path& path) const {
  struct stat st {};
  if (::stat((root_ / path).lexically_normal().c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    return std::nullopt;
  return FileStat{uint64_t(st.st_size),
                  int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + int64_t(st.st_mtim.tv_nsec)};
}

std::string DiskFileSystem::hash(const fs::path& path) const {
  const fs::path full = (root_ / path).lexically_normal();
  std::ifstream in(full, std::ios::binary);
  if (!in) throw std::runtime_error(full.string() + ": cannot read: " + std::strerror(errno));
  XXH3_state_t* st = XXH3_createState();
  XXH3_128bits_reset(st);
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    XXH3_128bits_update(st, buf.data(), size_t(in.gcount()));
  }
  const bool bad = in.bad();
  const XXH128_hash_t h = XXH3_128bits_digest(st);
  XXH3_freeState(st);
  if (bad) throw std::runtime_error(full.string() + ": read error");
  return hex128(h);
}

std::optional<std::string> DiskFileSystem::read(const fs::path& path) const {
  if (!stat(path)) return std::nullopt;
  std::ifstream in((root_ / path).lexically_normal(), std::ios::binary);
  if (!in) return std::nullopt;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  return text;
}

void DiskFileSystem::write(const fs::path& path, const std::string& text) {
  render::writeRecordAtomically((root_ / path).lexically_normal(), text);
}

// --- Plan ------------------------------------------------------------------------------

Plan::Plan(FileSystem& files, fs::path stateFile)
    : files_(files), stateFile_(std::move(stateFile)) {
  loadState();
}

void Plan::add(Stage stage) {
  for (const Stage& s : stages_) {
    if (s.id == stage.id) throw std::invalid_argument("stage '" + stage.id + "' is declared twice");
    for (const auto& o : s.outputs)
      for (const auto& p : stage.outputs)
        if (o == p)
          throw std::invalid_argument(p.string() + " is written by both '" + s.id + "' and '" +
                                      stage.id + "'");
  }
  for (size_t i = 0; i < stage.outputs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (stage.outputs[i] == stage.outputs[j])
        throw std::invalid_argument(stage.outputs[i].string() + " is written twice by '" +
                                    stage.id + "'");
  stages_.push_back(std::move(stage));
}

const Stage* Plan::producerOf(const fs::path& p) const {
  for (const Stage& s : stages_)
    for (const auto& o : s.outputs)
      if (o == p) return &s;
  return nullptr;
}

std::vector<const Stage*> Plan::order() const {
  // Depth-first topological sort in declaration order; a node met again while on the
  // stack closes a cycle.
  std::map<const Stage*, int> mark;  // 0 new, 1 on the stack, 2 done
  std::vector<const Stage*> out, stack;
  std::function<void(const Stage*)> visit = [&](const Stage* s) {
    if (mark[s] == 2) return;
    if (mark[s] == 1) {
      std::string chain;
      bool on = false;
      for (const Stage* t : stack) {
        on = on || t == s;
        if (on) chain += t->id + " -> ";
      }
      throw std::invalid_argument("the stages form a cycle: " + chain + s->id);
    }
    mark[s] = 1;
    stack.push_back(s);
    for (const auto& in : s->inputs)
      if (const Stage* p = producerOf(in)) visit(p);
    stack.pop_back();
    mark[s] = 2;
    out.push_back(s);
  };
  for (const Stage& s : stages_) visit(&s);
  return out;
}

std::string Plan::hashOf(const fs::path& path) {
  const std::optional<FileStat> st = files_.stat(path);
  if (!st) throw std::runtime_error(path.string() + ": no such file");
  const std::string key = path.generic_string();
  if (const auto it = inputs_.find(key); it != inputs_.end() && it->second.stat == *st)
    return it->second.hash;
  for (const auto& [id, rec] : state_)
    if (const auto it = rec.outputs.find(key); it != rec.outputs.end() && it->second.stat == *st)
      return it->second.hash;
  const std::string h = files_.hash(path);
  inputs_[key] = {h, *st};
  dirty_ = true;
  return h;
}

Plan::Key Plan::keyOf(const Stage& s, const std::map<std::string, std::string>& keys) {
  Key k;
  k.params = hashBytes(s.params);
  std::string text = "stage " + s.id + "\n" + s.params + "\n";
  for (const auto& in : s.inputs) {
    const Stage* p = producerOf(in);
    // A stage's own output is named by its producer's key, a file outside by its
    // contents: the key does not depend on where the files are.
    const std::string part = p ? "stage:" + p->id + ":" + keys.at(p->id) : hashOf(in);
    k.inputs[in.generic_string()] = part;
    text += "input " + part + "\n";
  }
  for (const auto& o : s.outputs) text += "output " + o.generic_string() + "\n";
  k.key = hashBytes(text);
  return k;
}

Decision Plan::decideOne(const Stage& s, const Key& key, bool force) {
  if (force) return {true, "forced"};
  const auto it = state_.find(s.id);
  if (it == state_.end()) return {true, "not baked before"};
  Recorded& rec = it->second;
  if (rec.key != key.key) {
    if (rec.params != key.params) return {true, "its parameters changed"};
    for (const auto& [path, part] : key.inputs) {
      const auto was = rec.inputs.find(path);
      if (was != rec.inputs.end() && was->second == part) continue;
      if (const Stage* p = producerOf(path)) return {true, "'" + p->id + "' changed before it"};
      return {true, path + " changed"};
    }
    return {true, "its inputs or outputs changed"};
  }
  for (const auto& o : s.outputs)
    if (!rec.outputs.count(o.generic_string()))
      return {true, o.generic_string() + " was not written before"};
  for (auto& [path, out] : rec.outputs) {
    const std::optional<FileStat> st = files_.stat(path);
    if (!st) return {true, path + " is missing"};
    if (*st == out.stat) continue;
    if (files_.hash(path) != out.hash) return {true, path + " was changed since the last bake"};
    out.stat = *st;  // touched, not changed: remember the new time, hash it no more
    dirty_ = true;
  }
  return {false, "unchanged since the last bake"};
}

std::vector<std::pair<const Stage*, Decision>> Plan::decide(bool force) {
  std::vector<std::pair<const Stage*, Decision>> out;
  std::map<std::string, std::string> keys;
  std::set<std::string> reruns;
  for (const Stage* s : order()) {
    const Key k = keyOf(*s, keys);
    keys[s->id] = k.key;
    Decision d = decideOne(*s, k, force);
    // A stage after one that reruns may get other inputs: say it would run too.
    for (const auto& in : s->inputs)
      if (const Stage* p = producerOf(in); p && reruns.count(p->id) && !d.run)
        d = {true, "'" + p->id + "' reruns before it"};
    if (d.run) reruns.insert(s->id);
    out.emplace_back(s, d);
  }
  return out;
}

std::vector<StageReport> Plan::execute(Runner& runner, bool force,
                                       const std::function<Progress&(const Stage&)>& progressFor,
                                       const std::function<void(const StageReport&)>& onStage) {
  std::vector<StageReport> reports;
  std::map<std::string, std::string> keys;
  std::set<std::string> failed;
  bool stop = false;
  for (const Stage* s : order()) {
    StageReport r;
    r.id = s->id;
    std::string blocker;
    for (const auto& in : s->inputs)
      if (const Stage* p = producerOf(in); p && failed.count(p->id)) blocker = p->id;
    if (stop) {
      r.ok = false;
      r.interrupted = true;
      r.decision = {false, "not run: interrupted"};
    } else if (!blocker.empty()) {
      r.ok = false;
      r.decision = {false, "not run: '" + blocker + "' failed"};
      failed.insert(s->id);
    } else {
      try {
        const Key k = keyOf(*s, keys);
        keys[s->id] = k.key;
        r.decision = decideOne(*s, k, force);
        if (r.decision.run) {
          const auto t0 = std::chrono::steady_clock::now();
          r.result = runner.run(*s, progressFor(*s));
          r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          Recorded rec{k.key, k.params, k.inputs, {}};
          std::vector<fs::path> written = s->outputs;
          for (const auto& w : r.result.wrote)
            if (std::find(written.begin(), written.end(), w) == written.end()) written.push_back(w);
          for (const auto& o : written) {
            const std::optional<FileStat> st = files_.stat(o);
            if (!st)
              throw std::runtime_error("stage '" + s->id + "' did not write " + o.generic_string());
            rec.outputs[o.generic_string()] = {files_.hash(o), *st};
          }
          state_[s->id] = rec;
          saveState();
        }
      } catch (const Interrupted&) {
        r.ok = false;
        r.interrupted = true;
        r.error = "interrupted";
        stop = true;
      } catch (const std::exception& e) {
        r.ok = false;
        r.error = e.what();
        r.failure = std::current_exception();
        failed.insert(s->id);
        // A failed stage's earlier record no longer describes its outputs' inputs.
        if (state_.erase(s->id)) saveState();
      }
    }
    if (onStage) onStage(r);
    reports.push_back(std::move(r));
  }
  if (dirty_) saveState();
  return reports;
}

std::map<fs::path, std::pair<std::string, std::string>> Plan::recordedOutputs() const {
  std::map<fs::path, std::pair<std::string, std::string>> out;
  for (const Stage& s : stages_)
    if (const auto it = state_.find(s.id); it != state_.end())
      for (const auto& [path, rec] : it->second.outputs) out[fs::path(path)] = {s.id, rec.hash};
  return out;
}

std::vector<fs::path> Plan::externalInputs() const {
  std::vector<fs::path> out;
  for (const Stage& s : stages_)
    for (const auto& in : s.inputs)
      if (!producerOf(in) && std::find(out.begin(), out.end(), in) == out.end()) out.push_back(in);
  return out;
}

void Plan::loadState() {
  if (stateFile_.empty()) return;
  const std::optional<std::string> text = files_.read(stateFile_);
  if (!text) return;
  try {
    const nlohmann::json j = nlohmann::json::parse(*text);
    if (j.at("format") != "mdfbake-state" || j.at("version") != kStateVersion)
      throw std::runtime_error("another format or version");
    const auto record = [](const nlohmann::json& f) {
      return FileRecord{f.at("xxh3_128").get<std::string>(),
                        {f.at("size").get<uint64_t>(), f.at("mtime_ns").get<int64_t>()}};
    };
    for (const auto& [id, st] : j.at("stages").items()) {
      Recorded rec{st.at("key").get<std::string>(),
                   st.at("params").get<std::string>(),
                   st.at("inputs").get<std::map<std::string, std::string>>(),
                   {}};
      for (const auto& [path, f] : st.at("outputs").items()) rec.outputs[path] = record(f);
      state_[id] = rec;
    }
    for (const auto& [path, f] : j.at("inputs").items()) inputs_[path] = record(f);
  } catch (const std::exception& e) {
    state_.clear();
    inputs_.clear();
    notes_.push_back(stateFile_.generic_string() + " cannot be read (" + e.what() +
                     "): every stage is baked again");
  }
}

void Plan::saveState() {
  if (stateFile_.empty()) return;
  const auto record = [](const FileRecord& f) {
    return nlohmann::json{
        {"xxh3_128", f.hash}, {"size", f.stat.size}, {"mtime_ns", f.stat.mtimeNs}};
  };
  nlohmann::json stages = nlohmann::json::object(), inputs = nlohmann::json::object();
  for (const auto& [id, rec] : state_) {
    nlohmann::json outs = nlohmann::json::object();
    for (const auto& [path, f] : rec.outputs) outs[path] = record(f);
    stages[id] = {
        {"key", rec.key}, {"params", rec.params}, {"inputs", rec.inputs}, {"outputs", outs}};
  }
  for (const fs::path& in : externalInputs())
    if (const auto it = inputs_.find(in.generic_string()); it != inputs_.end())
      inputs[it->first] = record(it->second);
  const nlohmann::json j = {{"format", "mdfbake-state"},
                            {"version", kStateVersion},
                            {"stages", stages},
                            {"inputs", inputs}};
  files_.write(stateFile_, j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  dirty_ = false;
}

}  // namespace bake
