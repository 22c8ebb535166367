#include "bake/plan.h"

#include <xxhash.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "render/atomic_file.h"

namespace cli::bake {

namespace {

std::string hex128(XXH128_hash_t h) {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return buf;
}

}  // namespace

std::string hashBytes(const std::string& bytes) {
  return hex128(XXH3_128bits(bytes.data(), bytes.size()));
}

std::string hashFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  XXH3_state_t* st = XXH3_createState();
  XXH3_128bits_reset(st);
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    XXH3_128bits_update(st, buf.data(), size_t(in.gcount()));
  }
  const XXH128_hash_t h = XXH3_128bits_digest(st);
  XXH3_freeState(st);
  return hex128(h);
}

Plan::Plan(fs::path stateFile) : stateFile_(std::move(stateFile)) { loadState(); }

void Plan::add(Stage stage) {
  for (const Stage& s : stages_) {
    if (s.id == stage.id) throw std::invalid_argument("stage '" + stage.id + "' is declared twice");
    for (const auto& o : s.outputs)
      for (const auto& p : stage.outputs)
        if (o == p)
          throw std::invalid_argument(p.string() + " is written by both '" + s.id + "' and '" + stage.id + "'");
  }
  stages_.push_back(std::move(stage));
}

const Stage* Plan::producerOf(const fs::path& p) const {
  for (const Stage& s : stages_)
    for (const auto& o : s.outputs)
      if (o == p) return &s;
  return nullptr;
}

std::vector<const Stage*> Plan::order() const {
  // Depth-first topological sort in declaration order; a grey node met again is a cycle.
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
      throw std::invalid_argument("the outputs form a cycle: " + chain + s->id);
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

std::string Plan::keyOf(const Stage& s, const std::map<std::string, std::string>& keys) const {
  std::string text = "stage " + s.id + "\n" + s.params + "\n";
  for (const auto& in : s.inputs) {
    const Stage* p = producerOf(in);
    text += "input " + in.string() + " " + (p ? "stage:" + keys.at(p->id) : hashFile(in)) + "\n";
  }
  for (const auto& o : s.outputs) text += "output " + o.string() + "\n";
  return hashBytes(text);
}

Decision Plan::decideOne(const Stage& s, const std::string& key, bool force) const {
  if (force) return {true, "--force"};
  const auto it = state_.find(s.id);
  if (it == state_.end()) return {true, "not baked before"};
  if (it->second.key != key) return {true, "its parameters or inputs changed"};
  for (const auto& o : s.outputs)
    if (!it->second.outputs.count(o.string())) return {true, o.filename().string() + " was not written before"};
  for (const auto& [path, hash] : it->second.outputs) {
    std::error_code ec;
    const fs::path o(path);
    if (!fs::exists(o, ec)) return {true, o.filename().string() + " is missing"};
    if (hashFile(o) != hash) return {true, o.filename().string() + " was changed since the last bake"};
  }
  return {false, "unchanged since the last bake"};
}

std::vector<std::pair<const Stage*, Decision>> Plan::decide(bool force) const {
  std::vector<std::pair<const Stage*, Decision>> out;
  std::map<std::string, std::string> keys;
  for (const Stage* s : order()) {
    keys[s->id] = keyOf(*s, keys);
    Decision d = decideOne(*s, keys[s->id], force);
    out.emplace_back(s, d);
  }
  return out;
}

std::vector<StageReport> Plan::execute(bool force, const std::function<bool()>& cancelled,
                                       const std::function<void(const StageReport&)>& onStage) {
  std::vector<StageReport> reports;
  std::map<std::string, std::string> keys;
  std::set<std::string> failed;
  for (const Stage* s : order()) {
    StageReport r{s->id, {}, true, {}, 0};
    std::string blocker;
    for (const auto& in : s->inputs)
      if (const Stage* p = producerOf(in); p && failed.count(p->id)) blocker = p->id;
    if (!blocker.empty()) {
      r.ok = false;
      r.decision = {false, "not run: '" + blocker + "' failed"};
      failed.insert(s->id);
    } else if (cancelled && cancelled()) {
      r.ok = false;
      r.decision = {false, "not run: interrupted"};
      failed.insert(s->id);
    } else {
      try {
        keys[s->id] = keyOf(*s, keys);
        r.decision = decideOne(*s, keys[s->id], force);
        if (r.decision.run) {
          const auto t0 = std::chrono::steady_clock::now();
          std::vector<fs::path> written = s->run();
          r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          written.insert(written.end(), s->outputs.begin(), s->outputs.end());
          Recorded rec{keys[s->id], {}};
          for (const auto& o : written) rec.outputs[o.string()] = hashFile(o);
          state_[s->id] = rec;
          saveState();
        }
      } catch (const std::exception& e) {
        r.ok = false;
        r.error = e.what();
        failed.insert(s->id);
      }
    }
    if (onStage) onStage(r);
    reports.push_back(r);
  }
  return reports;
}

std::map<fs::path, std::pair<std::string, std::string>> Plan::recordedOutputs() const {
  std::map<fs::path, std::pair<std::string, std::string>> out;
  for (const Stage& s : stages_)
    if (const auto it = state_.find(s.id); it != state_.end())
      for (const auto& [path, hash] : it->second.outputs) out[fs::path(path)] = {s.id, hash};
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
  std::error_code ec;
  if (!fs::exists(stateFile_, ec)) return;
  try {
    const toml::table t = toml::parse_file(stateFile_.string());
    for (const auto& [id, node] : t) {
      const toml::table* st = node.as_table();
      if (!st) continue;
      Recorded rec{st->get_as<std::string>("key") ? st->get_as<std::string>("key")->get() : "", {}};
      if (const toml::table* outs = st->get_as<toml::table>("outputs"))
        for (const auto& [path, h] : *outs)
          if (h.is_string()) rec.outputs[std::string(path.str())] = h.as_string()->get();
      state_[std::string(id.str())] = rec;
    }
  } catch (const std::exception&) {
    state_.clear();  // an unreadable state only costs a full rebake
  }
}

void Plan::saveState() const {
  toml::table t;
  for (const auto& [id, rec] : state_) {
    toml::table outs;
    for (const auto& [path, h] : rec.outputs) outs.insert(path, h);
    t.insert(id, toml::table{{"key", rec.key}, {"outputs", outs}});
  }
  std::ostringstream ss;
  ss << "# mdfbake bake state: the key of each stage at its last successful run\n" << t << "\n";
  render::writeTextAtomically(stateFile_, ss.str());
}

}  // namespace cli::bake
