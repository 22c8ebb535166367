// The scene-override flags of mdfbake preview and reference (--ex sets material.ex): one
// declaration a flag, naming the scene key it sets, so that every such flag has a scene
// key of the same meaning (man/mdfbake.1, SCENE FILES). And the merge of a stage's
// parameters: defaults, then the scene's own table, then the command line.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

struct SceneOverride {
  scene::ParamInfo info;             // name: the flag's ("delta_res" is --delta-res); help
  std::string key;                   // the scene key it sets: "environment.intensity"
  double lo = 0, hi = 0;             // Integer and Real
  std::vector<std::string> choices;  // Choice
  // Sets the scene from the checked value; throws ParamError for a value the scene
  // cannot take (a pit that does not fit, a file that is not there).
  std::function<void(scene::Scene&, const scene::Scalar&)> apply;
};

using OverrideTable = std::vector<SceneOverride>;

// The overrides of mdfbake preview and of mdfbake reference.
const OverrideTable& previewOverrides();
const OverrideTable& referenceOverrides();

// The overrides given, by name, checked (overrideValue).
using OverrideValues = std::map<std::string, scene::Scalar>;

// Checks command-line text for `o`; throws ParamError saying what is allowed.
scene::Scalar overrideValue(const SceneOverride& o, std::string_view text);

// Applies the given overrides to `s` in the order of `table`; throws ParamError
// "--flag value: why".
void applyOverrides(const OverrideTable& table, const OverrideValues& given, scene::Scene& s);

// A stage's parameters: R's defaults, then the scene's table [table.table()] when the scene
// has one (ParamError "file:line: ..." for a bad key), then those of `flags` named in
// `given` (the command line wins).
// The readers of [preview], [reference], [report], [export] and [shader] (each stage's
// ParamTable), for scene::loadScene: a scene file's errors in those tables come out with
// the rest of its errors.
const scene::StageTableChecks& stageTableChecks();

template <class R>
R stageParams(const scene::ParamTable<R>& table, const scene::Scene& s, const R& flags = R{},
              const std::set<std::string>& given = {}) {
  R r{};
  if (const auto it = s.stageTables.find(table.table()); it != s.stageTables.end())
    table.apply(r, it->second, s.name);
  for (const auto& p : table.params())
    if (given.count(p.info.name)) p.set(r, p.get(flags));
  return r;
}

}  // namespace bake
