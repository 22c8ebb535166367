// mdfbake bake --list-inputs / --list-outputs against what a bake writes, and --hermetic
// bakes against each other: every built-in scene (docs/scenes/*.toml) with every output
// kind it can have, shrunk to a few pixels so that each bakes in seconds.
#include <gtest/gtest.h>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"

namespace {

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::run;
using testing_cli::shellQuote;

std::vector<std::string> builtinScenes() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(MDF_SOURCE_DIR) / "docs/scenes"))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

toml::table& tableOf(toml::table& t, const std::string& key) {
  if (!t[key].is_table()) t.insert_or_assign(key, toml::table{});
  return *t[key].as_table();
}

// The built-in scene `name` at a few pixels, with every output the scene can make: the
// pits' and the export's where it has [normal_map.pits], the reference where it traces
// one material (no [[variation]]), the report for `withReport`.
std::string everyOutputScene(const std::string& name, bool withReport) {
  toml::table t =
      toml::parse_file((fs::path(MDF_SOURCE_DIR) / "docs/scenes" / (name + ".toml")).string());
  tableOf(t, "render").insert_or_assign("size", 16);
  const bool pits = t["normal_map"]["pits"].is_table();
  if (pits) {
    toml::table& p = *t["normal_map"]["pits"].as_table();
    p.insert_or_assign("size", 32);
    p.insert_or_assign("samples", 1);
    if (p["count"].value_or(int64_t(0)) > 16) p.insert_or_assign("count", 16);
  }
  tableOf(t, "lut").insert_or_assign("delta_res", 4);
  tableOf(t, "lut").insert_or_assign("h_res", 8);
  tableOf(t, "preview").insert_or_assign("frames", 2);
  tableOf(t, "preview").insert_or_assign("warmup", 0);
  tableOf(t, "reference").insert_or_assign("size", 16);
  tableOf(t, "reference").insert_or_assign("spp", 4);
  tableOf(t, "reference").insert_or_assign("cells", 32);  // not 8 vertices across a tiny pit
  tableOf(t, "report").insert_or_assign("size", 16);
  tableOf(t, "report").insert_or_assign("spp", 16);  // the convergence's at 1 and 4 spp
  tableOf(t, "report").insert_or_assign("frames", 1);
  tableOf(t, "report").insert_or_assign("cells", 32);
  tableOf(t, "shader").insert_or_assign("technique", "mdf");
  toml::table o;
  o.insert("dir", "out");
  for (const char* k : {"lut", "lut_warp", "preview", "cost_table", "shader"})
    o.insert(k, std::string(k) + (std::string(k) == "cost_table" ? ".json"
                                  : std::string(k) == "shader"   ? ".glsl"
                                  : std::string(k) == "preview"  ? ".png"
                                                                 : ".exr"));
  if (pits) {
    o.insert("normal_map", "maps/normal.png");  // in a folder of its own: created
    o.insert("height_map", "maps/height.exr");
    o.insert("ids", "maps/ids.png");
    o.insert("moments", "maps/moments.exr");
    o.insert("roughness_map", "gltf/roughness.png");
    o.insert("anisotropy_map", "gltf/anisotropy.png");
    o.insert("exponents", "exponents.exr");
    o.insert("normal_ktx2", "normal.ktx2");
    o.insert("normal_mips", "normal_mips.exr");
    o.insert("gltf", "gltf/material.gltf");
  }
  if (!t["variation"].is_array()) o.insert("reference", "reference.exr");
  if (withReport) o.insert("report", "report");
  t.insert_or_assign("outputs", o);
  std::ostringstream ss;
  ss << t;
  return ss.str();
}

// Every regular file under `dir`, relative to it.
std::set<std::string> filesUnder(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.insert(e.path().lexically_relative(dir).generic_string());
  return out;
}

nlohmann::json listing(const fs::path& scene, const std::string& flags) {
  const auto r = run("bake " + flags + " --json " + shellQuote(scene));
  EXPECT_EQ(r.status, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

class EveryScene : public ::testing::TestWithParam<std::string> {};

// The names --list-outputs gives are the files the bake writes, no more, no fewer; the
// text form is the JSON's paths; --list-inputs names the scene and nothing it writes.
TEST_P(EveryScene, ListedOutputsAreExactlyTheFilesABakeWrites) {
  const std::string name = GetParam();
  const fs::path dir = testing_cli::scratchDir("lists-" + name);
  const fs::path scene = dir / (name + ".toml");
  testing_cli::writeFile(scene, everyOutputScene(name, name == "fig10"));
  const nlohmann::json j = listing(scene, "--list-outputs --list-inputs");
  std::set<std::string> listed;
  std::vector<std::string> texts;
  for (const auto& o : j["outputs"]) {
    listed.insert(o["name"].get<std::string>());
    texts.push_back(o["path"].get<std::string>());
  }
  const auto text = run("bake --list-outputs " + shellQuote(scene));
  ASSERT_EQ(text.status, 0) << text.err;
  std::string joined;
  for (const auto& p : texts) joined += p + "\n";
  EXPECT_EQ(text.out, joined);
  EXPECT_TRUE(std::any_of(listed.begin(), listed.end(), [](const std::string& p) {
    return p.rfind("preview_", 0) == 0;
  })) << "the preview's per-technique images";
  ASSERT_EQ(j["inputs"].size(), 1u) << j.dump();  // the built-in scenes read no file
  EXPECT_EQ(fs::absolute(j["inputs"][0].get<std::string>()).lexically_normal(), scene);

  const auto bake = run("bake --quiet " + shellQuote(scene));
  ASSERT_EQ(bake.status, 0) << bake.err;
  EXPECT_EQ(filesUnder(dir / "out"), listed);
  if (name == "fig10") {
    EXPECT_TRUE(listed.count("report/report.md"));
    EXPECT_EQ(
        std::count_if(listed.begin(), listed.end(),
                      [](const std::string& p) { return p.rfind("report/reference-", 0) == 0; }),
        8)
        << "the full, shading-only and two convergence references, in pairs";
  }
  // The hermetic list: the same without the bake's own state, lock and log.
  const nlohmann::json h = listing(scene, "--hermetic --list-outputs");
  std::set<std::string> hermetic;
  for (const auto& o : h["outputs"]) hermetic.insert(o["name"].get<std::string>());
  std::set<std::string> own = listed;
  for (const auto& p : hermetic) own.erase(p);
  EXPECT_EQ(own,
            (std::set<std::string>{".mdfbake/lock", ".mdfbake/log.json", ".mdfbake/state.json"}));
}

// Two hermetic bakes of one scene into two directories: the same files, byte for byte,
// but those listed as not deterministic (the timings: the cost table, the report's
// verdict), which the manifest lists without a hash; no lock, state or log.
TEST_P(EveryScene, TwoHermeticBakesIntoTwoDirectoriesAreByteIdentical) {
  const std::string name = GetParam();
  const fs::path dir = testing_cli::scratchDir("hermetic-" + name);
  const fs::path scene = dir / "scenes" / (name + ".toml");
  testing_cli::writeFile(scene, everyOutputScene(name, name == "fig10"));
  const fs::path a = dir / "a", b = dir / "elsewhere/b";
  for (const fs::path& out : {a, b}) {
    const auto r = run("bake --quiet --hermetic --allow-outside -o " + shellQuote(out) + " " +
                       shellQuote(scene));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const nlohmann::json j =
      listing(scene, "--hermetic --list-outputs --allow-outside -o " + shellQuote(a));
  std::set<std::string> listed, timed;
  for (const auto& o : j["outputs"]) {
    listed.insert(o["name"].get<std::string>());
    if (!o["deterministic"].get<bool>()) timed.insert(o["name"].get<std::string>());
  }
  EXPECT_EQ(filesUnder(a), listed);
  EXPECT_EQ(filesUnder(b), listed);
  EXPECT_FALSE(fs::exists(a / ".mdfbake"));
  std::set<std::string> expectedTimed = {"cost_table.json"};
  if (name == "fig10")
    for (const char* f :
         {"report.md", "report.csv", "report.json", "report.html", "plot.png", "plot.svg"})
      expectedTimed.insert(std::string("report/") + f);
  EXPECT_EQ(timed, expectedTimed);
  for (const std::string& f : listed)
    if (!timed.count(f)) {
      EXPECT_TRUE(readFile(a / f) == readFile(b / f)) << f << " differs";
    }
  const nlohmann::json m = nlohmann::json::parse(readFile(a / "manifest.json"));
  EXPECT_EQ(m["scene"], name + ".toml");
  EXPECT_EQ(m["scene_xxh3_128"].get<std::string>().size(), 32u);
  for (const auto& o : m["outputs"])
    EXPECT_EQ(o.contains("xxh3_128"), !timed.count(o["path"].get<std::string>())) << o.dump();
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, EveryScene, ::testing::ValuesIn(builtinScenes()),
                         [](const auto& param) { return param.param; });

}  // namespace

namespace {

// A hermetic bake reads no MDFBAKE_* variable: its limits come from its flags alone. A
// normal-map file of 32 x 32 pixels against a limit of 16 pixels: refused where the limit
// is read, baked where it is not.
TEST(Hermetic, ReadsTheLimitsFromItsFlagsAloneNotFromTheEnvironment) {
  const fs::path dir = testing_cli::scratchDir("hermetic-knobs");
  testing_cli::writeFile(dir / "pits.toml", R"([normal_map.pits]
count = 4
size = 32
samples = 1
[outputs]
normal_map = "normal.png"
)");
  ASSERT_EQ(run("bake --quiet " + shellQuote(dir / "pits.toml")).status, 0);
  testing_cli::writeFile(dir / "map.toml", R"([render]
size = 16
techniques = ["nmap"]
[normal_map]
file = "out/normal.png"
[outputs]
dir = "baked"
preview = "preview.png"
)");
  const std::string scene = shellQuote(dir / "map.toml");
  // The map is an input of the preview; listed after the scene, relative to the working
  // directory as the depfile's paths are.
  const auto inputs = run("bake --list-inputs " + scene);
  ASSERT_EQ(inputs.status, 0) << inputs.err;
  const fs::path cwd = fs::current_path();
  EXPECT_EQ(inputs.out, (dir / "map.toml").lexically_relative(cwd).generic_string() + "\n" +
                            (dir / "out/normal.png").lexically_relative(cwd).generic_string() +
                            "\n");
  const std::string exe = MDFBAKE_EXE;
  const auto status = [](const std::string& cmd) {
    const int raw = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  };
  EXPECT_EQ(status("MDFBAKE_MAX_IMAGE_PIXELS=16 " + exe + " bake --quiet " + scene), 2);
  EXPECT_EQ(status("MDFBAKE_MAX_IMAGE_PIXELS=16 " + exe + " bake --quiet --hermetic " + scene), 0);
  EXPECT_EQ(status(exe + " bake --quiet --hermetic --max-image-pixels 16 " + scene), 2);
  EXPECT_EQ(status("MDFBAKE_MAX_MESH_BYTES=junk " + exe + " bake --list-outputs " + scene), 2);
  EXPECT_EQ(
      status("MDFBAKE_MAX_MESH_BYTES=junk " + exe + " bake --hermetic --list-outputs " + scene), 0);
  const auto bad = run("bake --hermetic --list-outputs --max-mesh-bytes junk " + scene);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--max-mesh-bytes \"junk\": expected a byte count"), std::string::npos)
      << bad.err;
}

}  // namespace
