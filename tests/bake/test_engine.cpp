// The bake engine: which stages a change of each scene key reruns (in process, with a
// fake runner), relocation, byte identity, depfiles under Make and Ninja, path checks,
// JSON with hostile paths, the directory lock and several scenes at once.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "../cli/cli_harness.h"
#include "bake/engine.h"
#include "bake/export.h"
#include "bake/preview.h"
#include "bake/reference.h"
#include "bake/report.h"
#include "bake/shader.h"
#include "scene/lut_params.h"
#include "scene/pits_params.h"

namespace fs = std::filesystem;
using testing_cli::filesUnder;
using testing_cli::readFile;
using testing_cli::run;
using testing_cli::shellQuote;
using testing_cli::writeFile;

namespace {

// A plane scene with every stage: pits, both tables, preview, reference, report.
const char* kEveryStage = R"(title = "every stage"
[render]
size = 32
techniques = ["nmap", "mdf", "lut-mdf"]
[geometry]
shape = "plane"
[camera]
fov = 40
[material]
ex = 100
ey = 10
[[light]]
direction = [0, 0.5, 1]
intensity = 2
[normal_map]
tiling = 2
[normal_map.pits]
count = 40
radius = 0.05
size = 64
samples = 1
seed = 3
[lut]
delta_res = 4
h_res = 8
[preview]
frames = 0
[reference]
size = 32
spp = 4
[report]
size = 32
spp = 4
[outputs]
normal_map = "n.png"
lut = "lut.exr"
lut_warp = "warp.exr"
preview = "p.png"
reference = "ref.exr"
report = "report"
)";

// Writes every declared output of a stage (a stand-in for the real work).
class FakeRunner final : public bake::Runner {
 public:
  explicit FakeRunner(fs::path dir) : dir_(std::move(dir)) {}
  bake::StageResult run(const bake::Stage& s, bake::Progress&) override {
    for (const auto& o : s.outputs) writeFile(dir_ / o, s.id + " " + s.params);
    return {};
  }

 private:
  fs::path dir_;
};

std::set<std::string> wouldRun(const fs::path& sceneFile) {
  bake::Bake engine(bake::loadJob(sceneFile.string()), {});
  std::set<std::string> ids;
  for (const auto& [stage, d] : engine.plan().decide(false))
    if (d.run) ids.insert(stage->id);
  return ids;
}

TEST(Engine, EverySceneKeyRerunsTheStagesItReaches) {
  const fs::path dir = testing_cli::scratchDir("engine-keys");
  writeFile(dir / "s.toml", kEveryStage);
  {
    bake::Bake engine(bake::loadJob((dir / "s.toml").string()), {});
    FakeRunner runner(engine.job().dir);
    for (const auto& r : engine.run(
             runner, [](const bake::Stage&) -> bake::Progress& { return bake::Progress::none(); }))
      ASSERT_TRUE(r.ok) << r.id << ": " << r.error;
  }
  ASSERT_EQ(wouldRun(dir / "s.toml"), std::set<std::string>{});
  {
    // One reference per scene and parameters: the report reads the reference stage's.
    bake::Bake engine(bake::loadJob((dir / "s.toml").string()), {});
    for (const bake::Stage& s : engine.plan().stages()) {
      if (s.id != "report") continue;
      EXPECT_NE(std::find(s.inputs.begin(), s.inputs.end(), fs::path("ref.exr")), s.inputs.end());
    }
  }
  struct Case {
    std::string from, to;
    std::set<std::string> rerun;
  };
  const std::set<std::string> scene = {"preview", "reference", "report"};
  const std::vector<Case> cases = {
      {"count = 40", "count = 41", {"pits", "preview", "reference", "report"}},
      {"seed = 3", "seed = 4", {"pits", "preview", "reference", "report"}},
      {"h_res = 8", "h_res = 16", {"lut", "lut-warp", "preview", "report"}},
      {"ex = 100", "ex = 120", {"lut", "preview", "reference", "report"}},
      {"size = 32\ntechniques", "size = 48\ntechniques", scene},
      {"fov = 40", "fov = 41", scene},
      {"intensity = 2", "intensity = 3", scene},
      {"tiling = 2", "tiling = 3", scene},
      {"title = \"every stage\"", "title = \"renamed\"", scene},
      {"frames = 0", "frames = 1", {"preview"}},
      {"spp = 4", "spp = 8", {"reference", "report"}},
      {"[report]\nsize = 32\nspp = 4", "[report]\nsize = 32\nspp = 8", {"report"}},
      {"[reference]\nsize = 32\nspp = 4",
       "[reference]\nsize = 16\nspp = 4",
       {"reference", "report"}},
      {"preview = \"p.png\"", "preview = \"q.png\"", {"preview"}},
      {"lut_warp = \"warp.exr\"", "lut_warp = \"w.exr\"", {"lut-warp"}},
      // Comments, spacing and key order are not parameters.
      {"[material]\nex = 100\ney = 10", "[material]\n# a comment\ney = 10\nex   = 100", {}},
  };
  for (const Case& c : cases) {
    std::string text = kEveryStage;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    writeFile(dir / "s.toml", text);
    EXPECT_EQ(wouldRun(dir / "s.toml"), c.rerun) << c.from << " -> " << c.to;
  }
}

// A scene of the fast stages, baked for real.
const char* kFast = R"(title = "fast"
[material]
ex = 50
ey = 5
[normal_map.pits]
count = 30
radius = 0.06
size = 64
samples = 2
seed = 5
[lut]
delta_res = 2
h_res = 8
[outputs]
dir = "out"
normal_map = "n.png"
height_map = "h.exr"
moments = "m.exr"
lut = "lut.exr"
lut_warp = "warp.exr"
)";

TEST(Engine, ACopiedSceneWithItsOutputsRebakesNothing) {
  const fs::path a = testing_cli::scratchDir("engine-reloc-a"),
                 b = testing_cli::scratchDir("engine-reloc-b");
  writeFile(a / "scenes/s.toml", kFast);
  ASSERT_EQ(run("bake --quiet " + shellQuote(a / "scenes/s.toml")).status, 0);
  // Copied without keeping times: every file is hashed again, and matches.
  fs::remove_all(b);
  fs::copy(a, b, fs::copy_options::recursive);
  const auto plan = run("bake --dry-run " + shellQuote(b / "scenes/s.toml"));
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_EQ(plan.out.find("would run"), std::string::npos) << plan.out;
  const std::string manifest = readFile(b / "scenes/out/manifest.json");
  EXPECT_EQ(manifest.find(a.string()), std::string::npos) << "an absolute path in the manifest";
  EXPECT_EQ(readFile(b / "scenes/out/.mdfbake/state.json").find(a.string()), std::string::npos);
  const auto rebake = run("bake --progress " + shellQuote(b / "scenes/s.toml"));
  ASSERT_EQ(rebake.status, 0) << rebake.err;
  EXPECT_EQ(rebake.err.find(" ran "), std::string::npos) << rebake.err;
}

// A bake with nothing to do never loads OpenImageIO (adapters/oiio/src/oiio_backend.h): the
// dynamic loader's log shows the image module in the first bake and not in the second.
TEST(Engine, ARebakeWithNothingToDoDoesNotLoadTheImageModule) {
  const fs::path dir = testing_cli::scratchDir("engine-lazy-oiio");
  writeFile(dir / "s.toml", kFast);
  ::setenv("LD_DEBUG", "files", 1);
  const auto first = run("bake --quiet " + shellQuote(dir / "s.toml"));
  const auto second = run("bake --quiet " + shellQuote(dir / "s.toml"));
  ::unsetenv("LD_DEBUG");
  ASSERT_EQ(first.status, 0) << first.err;
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_NE(first.err.find("mdfbake-oiio.so"), std::string::npos);
  EXPECT_EQ(second.err.find("mdfbake-oiio.so"), std::string::npos);
  EXPECT_EQ(second.err.find("libOpenImageIO"), std::string::npos);
}

TEST(Engine, SameBytesAcrossThreadCountsAndDirectories) {
  const fs::path a = testing_cli::scratchDir("engine-bytes-a"),
                 b = testing_cli::scratchDir("engine-bytes-b");
  writeFile(a / "s.toml", kFast);
  writeFile(b / "deeper/s.toml", kFast);
  ASSERT_EQ(run("bake --quiet --threads 1 " + shellQuote(a / "s.toml")).status, 0);
  ASSERT_EQ(run("bake --quiet --threads 2 " + shellQuote(b / "deeper/s.toml")).status, 0);
  auto fa = filesUnder(a / "out"), fb = filesUnder(b / "deeper/out");
  for (auto* f : {&fa, &fb}) {
    // The bake's own folder holds modification times, the lock's pid and the stages'
    // seconds; every deliverable, manifest.json included, is byte-identical.
    f->erase(".mdfbake/state.json");
    f->erase(".mdfbake/lock");
    f->erase(".mdfbake/log.json");
  }
  ASSERT_EQ(fa.size(), 6u);
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between the two bakes";
  }
}

TEST(Engine, MakeAndNinjaRebuildWhenADepfileInputChanges) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "make's and ninja's use of the depfile: the Release run covers it";
#endif
  for (const std::string tool : {"make", "ninja"}) {
    if (std::system(("command -v " + tool + " >/dev/null").c_str()) != 0) {
      ADD_FAILURE() << tool << " is not installed (scripts/setup.sh installs it)";
      continue;
    }
    const fs::path dir = testing_cli::scratchDir("engine-" + tool);
    // A scene reading a map from a file: the depfile must name it.
    ASSERT_EQ(
        run("pits --quiet --size 32 --count 5 --radius 0.1 -o " + shellQuote(dir / "maps/n.png"))
            .status,
        0);
    writeFile(dir / "preview.toml", R"(title = "reads a file"
[render]
size = 16
techniques = ["nmap"]
[preview]
frames = 0
[normal_map]
file = "maps/n.png"
[outputs]
dir = "out"
preview = "p.png"
)");
    const std::string bake =
        std::string(MDFBAKE_EXE) + " bake --quiet preview.toml --depfile out/p.d";
    if (tool == "make")
      writeFile(dir / "Makefile", "out/manifest.json:\n\t" + bake + "\n-include out/p.d\n");
    else
      writeFile(dir / "build.ninja", "rule bake\n  command = " + bake +
                                         "\n  depfile = out/p.d\nbuild out/manifest.json: "
                                         "bake preview.toml\n");
    const std::string cmd = "cd " + shellQuote(dir) + " && " + tool + " 2>&1";
    ASSERT_EQ(std::system((cmd + " >/dev/null").c_str()), 0) << tool;
    const std::string dep = readFile(dir / "out/p.d");
    EXPECT_EQ(dep.rfind("out/manifest.json:", 0), 0u) << dep;
    EXPECT_NE(dep.find("maps/n.png"), std::string::npos) << dep;
    EXPECT_EQ(dep.find(dir.string()), std::string::npos) << "absolute paths: " << dep;
    const auto manifestTime = fs::last_write_time(dir / "out/manifest.json");
    // Up to date: the tool does nothing.
    ASSERT_EQ(std::system((cmd + " >/dev/null").c_str()), 0);
    EXPECT_EQ(fs::last_write_time(dir / "out/manifest.json"), manifestTime) << tool << " reran";
    // The map changes: the tool reruns the bake, and the preview stage runs.
    ASSERT_EQ(
        run("pits --quiet --size 32 --count 6 --radius 0.1 -o " + shellQuote(dir / "maps/n.png"))
            .status,
        0);
    fs::last_write_time(dir / "maps/n.png", manifestTime + std::chrono::seconds(5));
    ASSERT_EQ(std::system((cmd + " >/dev/null").c_str()), 0);
    EXPECT_NE(fs::last_write_time(dir / "out/manifest.json"), manifestTime)
        << tool << " did not rerun";
  }
}

TEST(Engine, HostilePathsGiveValidJsonEverywhere) {
  const fs::path dir = testing_cli::scratchDir("engine-json") / "we\"ird \\ dir \xc3\xbc";
  writeFile(dir / "s.toml", kFast);
  const auto r =
      run("bake --json " + shellQuote(dir / "s.toml") + " --depfile " + shellQuote(dir / "d d.d"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("scene").get<std::string>(), (dir / "s.toml").string());
  EXPECT_TRUE(j.at("ok").get<bool>());
  const auto manifest = nlohmann::json::parse(readFile(dir / "out/manifest.json"));
  EXPECT_EQ(manifest.at("outputs").size(), 5u);
  EXPECT_NO_THROW(nlohmann::json::parse(readFile(dir / "out/.mdfbake/state.json")));
  const auto plan = run("bake --dry-run --json " + shellQuote(dir / "s.toml"));
  EXPECT_NO_THROW(nlohmann::json::parse(plan.out)) << plan.out;
}

TEST(Engine, BadOutputPathsExitTwoBeforeAnythingIsWritten) {
  const fs::path dir = testing_cli::scratchDir("engine-paths");
  fs::create_directories(dir / "elsewhere");
  struct Case {
    std::string outputs, expect;
  };
  // ([outputs] dir itself may be anywhere: tests/cli/test_out_dir.cpp.)
  const std::vector<Case> cases = {
      {"lut = \"../l.exr\"\n", "outputs.lut = \"../l.exr\" is outside"},
      {"lut = \"link/l.exr\"\n", "through a symbolic link"},
      {"lut = \"a.exr\"\nlut_warp = \"a.exr\"\n", "is written by both 'lut' and 'lut-warp'"},
      {"lut = \"../s.toml\"\n", "outside"},
  };
  for (const Case& c : cases) {
    fs::remove_all(dir / "out");
    fs::create_directories(dir / "out");
    fs::create_directory_symlink(dir / "elsewhere", dir / "out/link");
    writeFile(dir / "s.toml", std::string("[lut]\ndelta_res = 2\nh_res = 8\n[outputs]\n") +
                                  (c.outputs.rfind("dir", 0) == 0 ? "" : "dir = \"out\"\n") +
                                  c.outputs);
    const auto r = run("bake " + shellQuote(dir / "s.toml"));
    EXPECT_EQ(r.status, 2) << c.outputs << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.outputs << r.err;
    EXPECT_EQ(filesUnder(dir / "out").size(), 0u) << c.outputs;
    EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  }
  // An implicit output (the depfile) may not take an output's name, nor the scene's.
  {
    writeFile(dir / "s.toml", "[lut]\ndelta_res = 2\nh_res = 8\n[outputs]\nlut = \"l.exr\"\n");
    const auto r =
        run("bake " + shellQuote(dir / "s.toml") + " --depfile " + shellQuote(dir / "out/l.exr"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("name the same file"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out/l.exr"));
  }
  writeFile(dir / "s.toml", "[lut]\ndelta_res = 2\nh_res = 8\n[outputs]\nlut = \"l.exr\"\n");
  const auto r =
      run("bake " + shellQuote(dir / "s.toml") + " --depfile " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("s.toml"), std::string::npos) << r.err;
  EXPECT_EQ(readFile(dir / "s.toml").rfind("[lut]", 0), 0u);
}

// A stage's own check of an output (its format by extension) is named, in a bake, by the
// scene's line and [outputs] key, not by the command's flag; nothing is written.
TEST(Engine, AStageRefusingAnOutputNamesTheSceneKeyAndLine) {
  const fs::path dir = testing_cli::scratchDir("engine-stage-names");
  struct Case {
    std::string outputs, expect;
  };
  const std::vector<Case> cases = {
      {"lut = \"l.png\"\n", "s.toml:8: outputs.lut = \"l.png\": a LUT is written as OpenEXR"},
      {"normal_map = \"n.png\"\nmoments = \"n.png.png\"\n",
       "s.toml:9: outputs.moments = \"n.png.png\""},
      {"preview = \"p.txt\"\n", "s.toml:8: outputs.preview = \"p.txt\": the contact sheet"},
      {"reference = \"r.png\"\n", "s.toml:8: outputs.reference = \"r.png\""},
  };
  for (const Case& c : cases) {
    fs::remove_all(dir / "out");
    writeFile(
        dir / "s.toml",
        "[lut]\ndelta_res = 2\nh_res = 8\n[normal_map.pits]\ncount = 4\nsize = 32\n[outputs]\n" +
            c.outputs);
    const auto r = run("bake " + shellQuote(dir / "s.toml"));
    EXPECT_EQ(r.status, 2) << c.outputs << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.outputs << r.err;
    EXPECT_EQ(r.err.find(" -o "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out") && !fs::is_empty(dir / "out")) << c.outputs;
  }
}

TEST(Engine, ASecondBakeIntoTheSameDirectoryIsRefused) {
  const fs::path dir = testing_cli::scratchDir("engine-lock");
  writeFile(dir / "s.toml", kFast);
  bake::DirectoryLock held(dir / "out");
  const auto r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("another bake is writing into"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::to_string(::getpid())), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out/n.png"));
}

TEST(Engine, SeveralScenesReportEveryOneInJson) {
  const fs::path dir = testing_cli::scratchDir("engine-many");
  writeFile(dir / "good.toml", kFast);
  writeFile(dir / "bad.toml", "[lut]\nh_res = 1\n[outputs]\nlut = \"l.exr\"\n");
  const auto r = run("bake --jobs 2 --json " + shellQuote(dir / "good.toml") + " " +
                     shellQuote(dir / "bad.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> scenes;
  while (std::getline(lines, line)) scenes.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(scenes.size(), 2u) << r.out;
  EXPECT_TRUE(scenes[0].at("ok").get<bool>());
  EXPECT_NE(scenes[0].at("scene").get<std::string>().find("good.toml"), std::string::npos);
  EXPECT_FALSE(scenes[1].at("ok").get<bool>());
  EXPECT_NE(scenes[1].at("error").get<std::string>().find("bad.toml:2: lut.h_res"),
            std::string::npos)
      << scenes[1];
}

// Each stage's table is the one declaration of its keys: the man page's entry for the
// table (".B [name]" up to the next ".TP", the one of the SCENE FILES list) names every one.
template <class R>
void expectKeysInManPage(const scene::ParamTable<R>& table, const std::string& man) {
  const std::string header = ".B [" + table.table() + "]\n";
  size_t best = 0;
  std::string missing;
  for (size_t at = man.find(header); at != std::string::npos; at = man.find(header, at + 1)) {
    const std::string entry = man.substr(at, man.find(".TP", at) - at);
    size_t named = 0;
    std::string absent;
    for (const auto& p : table.params())
      if (entry.find(p.info.name) != std::string::npos)
        ++named;
      else
        absent += " " + p.info.name;
    if (named >= best) best = named, missing = absent;
  }
  EXPECT_EQ(best, table.params().size())
      << "the man page's [" << table.table() << "] entry lacks" << missing;
}

TEST(Engine, EveryTableKeyIsInTheManPage) {
  const std::string man = std::regex_replace(
      readFile(std::string(MDF_SOURCE_DIR) + "/man/mdfbake.1"), std::regex(R"(\\-)"), "-");
  ASSERT_FALSE(man.empty());
  expectKeysInManPage(scene::pitsTable(), man);
  expectKeysInManPage(scene::lutTable(), man);
  expectKeysInManPage(bake::previewTable(), man);
  expectKeysInManPage(bake::referenceTable(), man);
  expectKeysInManPage(bake::reportTable(), man);
  expectKeysInManPage(bake::exportTable(), man);
  expectKeysInManPage(bake::shaderTable(), man);
}

}  // namespace

namespace {

// [outputs] shader is the filtered form where the scene's render.filter asks for it for
// the include's technique (one filter for all, or the technique's entry of a list), with
// the moments' samplers at [shader] moments_binding and the next unit.
TEST(ShaderStage, TheIncludeIsFilteredWhereTheScenesFilterAsksForIt) {
  const fs::path dir = testing_cli::scratchDir("shader-filtered");
  auto request = [&](const std::string& render, const std::string& technique) {
    bake::ShaderRequest r;
    r.scene = scene::parseScene("[render]\n" + render, "s.toml", dir);
    r.params.technique = technique;
    r.params.momentsBinding = 4;
    r.output = dir / "m.glsl";
    return r;
  };
  const bake::ShaderRequest one = request("techniques = [\"mobius\"]\nfilter = \"moments\"\n", "");
  EXPECT_TRUE(bake::shaderFiltered(one));
  const char* list = "techniques = [\"mdf\", \"frame\"]\nfilter = [\"none\", \"moments\"]\n";
  EXPECT_TRUE(bake::shaderFiltered(request(list, "frame")));
  EXPECT_FALSE(bake::shaderFiltered(request(list, "mdf")));
  EXPECT_FALSE(bake::shaderFiltered(request("filter = \"moments\"\n", "aniso")));
  EXPECT_FALSE(bake::shaderFiltered(request("techniques = [\"mobius\"]\n", "")));

  bake::runShader(one, bake::Progress::none());
  const std::string text = readFile(one.output);
  EXPECT_NE(text.find("mdfbakeSpecularFiltered(vec2 st, vec3 l, vec3 v, out vec3 n)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("layout(binding = 4) uniform sampler2D uMoments;"), std::string::npos);
  EXPECT_NE(text.find("layout(binding = 5) uniform sampler2D uMomentsXy;"), std::string::npos);
  EXPECT_EQ(text.find("vec3 mdfbakeSpecular(vec3"), std::string::npos);
  bake::runShader(request("techniques = [\"mobius\"]\n", ""), bake::Progress::none());
  EXPECT_EQ(readFile(one.output).find("uMoments"), std::string::npos);
}

}  // namespace
