// mdfbake emit ninja|bazel SCENES...: a build file that bakes each scene as one hermetic
// action (mdfbake bake --hermetic), its inputs and outputs from the scene's plan, the same
// lists as bake --list-inputs and --list-outputs (bake::Bake::inputs, outputs).
#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <climits>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "bake/engine.h"
#include "commands.h"
#include "common.h"
#include "files/atomic_file.h"

namespace cli {

namespace emitting {

namespace fs = std::filesystem;

struct EmitOptions {
  std::string format;  // ninja, bazel
  std::vector<std::string> scenes;
  std::string output;                    // empty: standard output
  std::string program;                   // ninja: the mdfbake the file runs (default: this one)
  std::string rules = "//:mdfbake.bzl";  // bazel: the label mdfbake_material is loaded from
};

// One scene as a build action: its files relative to the build file's directory.
struct Action {
  std::string name;  // bazel: the target's name
  std::string scene;
  std::vector<std::string> inputs;  // besides the scene
  std::vector<std::string> outputs;
  std::vector<std::string> timed;  // outputs that differ from run to run (timings)
};

// The program running: what a Ninja file calls unless --program names another.
fs::path thisProgram() {
  std::vector<char> buf(PATH_MAX + 1);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) throw std::runtime_error("cannot find the program (/proc/self/exe); give --program");
  return fs::path(std::string(buf.data(), size_t(n)));
}

// A target name from a scene's file stem: letters, digits, '_', '-' and '.' kept.
std::string targetName(const fs::path& scene) {
  std::string n = scene.stem().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  return n.empty() ? "scene" : n;
}

// A path for a Ninja build line: '$', ' ', ':' and newlines escaped.
std::string ninjaEscape(const std::string& path) {
  std::string s;
  for (char c : path) {
    if (c == '\n') throw UsageError(fmt::format("\"{}\": a newline in a path", path));
    if (c == '$' || c == ' ' || c == ':') s += '$';
    s += c;
  }
  return s;
}

// A Starlark string literal.
std::string starlark(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') throw UsageError(fmt::format("\"{}\": a newline in a path", s));
    out += c;
  }
  return out + "\"";
}

// Each scene's action. Bazel: the outputs by their names in the output directory (the
// rule's), inputs inside the package; Ninja: the paths the bake writes, from `base`.
std::vector<Action> actionsOf(const EmitOptions& o, const fs::path& base) {
  const bool bazel = o.format == "bazel";
  std::vector<Action> out;
  std::map<std::string, std::string> names;  // target name -> scene
  for (const std::string& source : o.scenes) {
    const auto rel = [&](const fs::path& p) {
      return fs::absolute(p).lexically_normal().lexically_relative(base).generic_string();
    };
    const auto inPackage = [&](const std::string& r, const std::string& what) {
      if (bazel && (r.empty() || r == ".." || r.rfind("../", 0) == 0))
        throw UsageError(
            fmt::format("{}: {} is outside the package {} (the directory of -o): a Bazel package "
                        "declares its own files only",
                        source, what, base.string()));
      return r;
    };
    bake::BakeJob job =
        bake::loadJob(source, bazel ? base / ("." + targetName(source) + ".out") : fs::path());
    const bake::Bake engine(std::move(job), {false, bazel, {}, {}, true});
    Action a;
    a.name = targetName(source);
    if (const auto [it, fresh] = names.emplace(a.name, source); !fresh)
      throw UsageError(
          fmt::format("{} and {}: two scenes named {} (each is a target named by its file stem)",
                      it->second, source, a.name));
    a.scene = inPackage(rel(engine.job().sceneFile), "the scene");
    const std::vector<fs::path> inputs = engine.inputs();
    for (size_t k = 1; k < inputs.size(); ++k)
      a.inputs.push_back(inPackage(rel(inputs[k]), "input " + inputs[k].string()));
    for (const bake::PlannedOutput& p : engine.outputs()) {
      if (p.directory) continue;
      const std::string name = p.path.lexically_normal().generic_string();
      if (bazel && (name.rfind("../", 0) == 0 || p.path.is_absolute()))
        throw UsageError(
            fmt::format("{}: output {} leaves the output directory: a Bazel rule "
                        "declares files in its own",
                        source, name));
      a.outputs.push_back(bazel ? name : rel(engine.job().dir / p.path));
      if (!p.deterministic) a.timed.push_back(a.outputs.back());
    }
    out.push_back(std::move(a));
  }
  return out;
}

std::string ninjaFile(const EmitOptions& o, const std::vector<Action>& actions) {
  const fs::path program = o.program.empty() ? thisProgram() : fs::absolute(o.program);
  const fs::path module = program.parent_path() / "mdfbake-oiio.so";
  std::string implicit = " $\n    $mdfbake";
  if (fs::exists(module)) implicit.append(" $\n    ").append(ninjaEscape(module.string()));
  std::string s =
      "# Written by mdfbake emit ninja: one hermetic bake a scene (mdfbake bake --hermetic),\n"
      "# its inputs and outputs those of mdfbake bake --list-inputs and --list-outputs.\n"
      "ninja_required_version = 1.3\n"
      "mdfbake = " +
      ninjaEscape(program.string()) +
      "\n\n"
      "rule mdfbake_bake\n"
      "  command = $mdfbake bake --hermetic --quiet -- $in\n"
      "  description = mdfbake bake $in\n";
  for (const Action& a : actions) {
    s += "\nbuild";
    // One path a line ("$" and a newline continue a Ninja line).
    for (const std::string& p : a.outputs) s.append(" $\n    ").append(ninjaEscape(p));
    s.append(": mdfbake_bake ").append(ninjaEscape(a.scene)).append(" |");
    for (const std::string& p : a.inputs) s.append(" $\n    ").append(ninjaEscape(p));
    s.append(implicit).append("\n");
  }
  return s;
}

std::string bazelFile(const EmitOptions& o, const std::vector<Action>& actions) {
  std::string s =
      "# Written by mdfbake emit bazel: one mdfbake_material a scene, its outs those of\n"
      "# mdfbake bake --hermetic --list-outputs, its data those of --list-inputs.\n"
      "load(" +
      starlark(o.rules) + ", \"mdfbake_material\")\n";
  const auto list = [](const std::vector<std::string>& items) {
    if (items.empty()) return std::string("[]");
    std::string l = "[\n";
    for (const std::string& i : items) l += "        " + starlark(i) + ",\n";
    return l + "    ]";
  };
  for (const Action& a : actions) {
    s += "\nmdfbake_material(\n    name = " + starlark(a.name) +
         ",\n    scene = " + starlark(a.scene) + ",\n    data = " + list(a.inputs) + ",\n";
    if (!a.timed.empty()) {
      s += "    # Timings, different at each run:";
      for (const std::string& t : a.timed) s += " " + t;
      s += "\n";
    }
    s += "    outs = " + list(a.outputs) + ",\n)\n";
  }
  return s;
}

int runEmit(const EmitOptions& o) {
  const fs::path base = o.output.empty() ? fs::current_path()
                                         : fs::absolute(o.output).lexically_normal().parent_path();
  const std::vector<Action> actions = actionsOf(o, base);
  const std::string text = o.format == "ninja" ? ninjaFile(o, actions) : bazelFile(o, actions);
  if (o.output.empty())
    std::cout << text;
  else
    render::writeTextAtomically(o.output, text);
  return kExitOk;
}

}  // namespace emitting

Command registerEmit(CLI::App& root) {
  auto o = std::make_shared<emitting::EmitOptions>();
  CLI::App* cmd = root.add_subcommand(
      "emit",
      "Write a build file (Ninja or Bazel) that bakes each scene as one hermetic action, its "
      "inputs and outputs declared: those of bake --list-inputs and --list-outputs.");
  cmd->add_option("format", o->format, "ninja or bazel")
      ->required()
      ->check(CLI::IsMember({"ninja", "bazel"}));
  cmd->add_option("scenes", o->scenes, "scene files (TOML) with an [outputs] table")->required();
  cmd->add_option("-o,--output", o->output,
                  "the build file (default: standard output); paths are relative to its "
                  "directory (Bazel: the package, which holds the scenes and their inputs)");
  cmd->add_option("--program", o->program,
                  "ninja: the mdfbake the file runs (default: this program)");
  cmd->add_option("--rules", o->rules,
                  "bazel: the label of mdfbake.bzl to load mdfbake_material from")
      ->capture_default_str();
  return {cmd, [o] { return emitting::runEmit(*o); }};
}

}  // namespace cli
