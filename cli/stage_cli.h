// What the stage subcommands (preview, reference, report) share: the scene-override flags
// of bake/overrides.h as CLI11 options, the scene options, and the --json line.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iostream>
#include <string>

#include "bake/overrides.h"
#include "params_cli.h"
#include "scene/scene.h"

namespace cli {

// One option an override, `--name` with its help, what it allows and the scene key it
// sets; a given value is checked at once (a bad one is a CLI11 validation error, exit 2)
// and kept in `values` for applyOverrides after the scene is read.
inline void addOverrides(CLI::App& cmd, const bake::OverrideTable& table,
                         bake::OverrideValues& values) {
  for (const bake::SceneOverride& o : table) {
    const std::string flag = o.info.flag();
    cmd.add_option_function<std::string>(
        flag,
        [&o, &values, flag](const std::string& text) {
          try {
            values[o.info.name] = bake::overrideValue(o, text);
          } catch (const scene::ParamError& e) {
            throw CLI::ValidationError(flag, flag + " " + text + ": " + e.what());
          }
        },
        paramHelp(o.info, o.key));
  }
}

// The scene a stage reads: a file, or a built-in by --scene.
struct SceneChoice {
  std::string file, name;
};
inline void addSceneOptions(CLI::App& cmd, SceneChoice& s, const std::string& fileHelp,
                            const std::string& nameNote) {
  cmd.add_option("scene_file", s.file, fileHelp);
  std::string names;
  for (const auto& n : scene::builtinSceneNames()) names += (names.empty() ? "" : "|") + n;
  cmd.add_option("--scene", s.name,
                 "a built-in scene: " + names + " (default: default" + nameNote + ")")
      ->check(CLI::IsMember(scene::builtinSceneNames()));
}

// The --json line of a stage: its summary with "command" first. Paths are bytes and need
// not be UTF-8: an invalid byte is written as U+FFFD, so that the line stays valid JSON.
inline void printJson(const std::string& command, const nlohmann::json& summary) {
  nlohmann::ordered_json j;
  j["command"] = command;
  for (const auto& [k, v] : summary.items()) j[k] = v;
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace cli
