// A stage's parameter table (scene/params.h) as CLI11 options: one flag a parameter,
// `--name` with '-' for '_', its help line and what it allows. The same table reads the
// scene's keys, so a flag and its scene key cannot drift apart.
#pragma once

#include <CLI/CLI.hpp>

#include <set>
#include <string>

#include "scene/params.h"
#include "scene/pits_params.h"

namespace cli {

// A parameter's --help line: its help, what it allows, its unit and its scene key
// ("[normal_map.pits] radius", "normal_map.pits.radius").
inline std::string paramHelp(const scene::ParamInfo& info, const std::string& sceneKey) {
  return info.help + " (" + info.allowed + (info.unit.empty() ? "" : "; " + info.unit) +
         "; scene: " + sceneKey + ")";
}

// Adds every parameter of `table` to `cmd`, writing into `request` when given on the
// command line; `given` (may be null) collects the names of those given. A bad value is
// a CLI11 validation error naming the flag and what it allows (exit status 2).
template <class R>
void addParams(CLI::App& cmd, const scene::ParamTable<R>& table, R& request,
               std::set<std::string>* given = nullptr) {
  for (const auto& p : table.params()) {
    const std::string flag = p.info.flag();
    const std::string help = paramHelp(p.info, "[" + table.table() + "] " + p.info.name);
    auto apply = [&table, &p, &request, given, flag](const std::string& text) {
      try {
        table.setText(request, p, text);
      } catch (const scene::ParamError& e) {
        throw CLI::ValidationError(flag, flag + " " + text + ": " + e.what());
      }
      if (given) given->insert(p.info.name);
    };
    if (p.info.kind == scene::ParamKind::Flag)
      cmd.add_flag_function(
          flag, [apply](int64_t n) { apply(n > 0 ? "true" : "false"); }, help);
    else
      cmd.add_option_function<std::string>(flag, apply, help)
          ->default_str(scene::detail::toText(p.get(request)));
  }
}

// The pits parameters of a command's flags resolved (scene::resolvePits), once, where they
// enter; a rule between keys is a ParamError naming the flag ("--radius 0.3: a pit must
// fit in half a tile ...", exit status 2).
inline scene::ResolvedPits resolvePitsFlags(const scene::PitsParams& params,
                                            const std::set<std::string>& given) {
  try {
    return scene::resolvePits(params, given);
  } catch (const scene::ParamConflict& e) {
    throw scene::ParamError(scene::pitsTable().flagMessage(scene::applyPreset(params, given), e));
  }
}

}  // namespace cli
