// mdfbake bake end to end: only the stages a scene asks for, incremental reruns,
// malformed scenes, interruption, depfile and manifest.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <xxhash.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "../cli/cli_harness.h"

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::run;
using testing_cli::writeFile;

namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

const char* kLutScene = R"(title = "one LUT"
[material]
ex = 100
ey = 10
[lut]
variant = "mdf"
delta_res = 4
h_res = 8
[outputs]
dir = "out"
lut = "lut.exr"
)";

TEST(Bake, OneOutputRunsOneStageThenNothing) {
  const auto dir = testing_cli::scratchDir("bake-one");
  writeFile(dir / "s.toml", kLutScene);
  const auto plan = run("bake --dry-run " + (dir / "s.toml").string());
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_EQ(count(plan.out, "would run"), 1) << plan.out;
  EXPECT_NE(plan.out.find("lut would run (not baked before)"), std::string::npos) << plan.out;
  EXPECT_FALSE(fs::exists(dir / "out"));  // a dry run writes nothing

  const auto first = run("bake " + (dir / "s.toml").string());
  ASSERT_EQ(first.status, 0) << first.err;
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"lut.exr", "manifest.json", ".mdfbake"}));

  const auto second = run("bake --progress " + (dir / "s.toml").string());
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_NE(second.err.find("lut skipped (unchanged since the last bake)"), std::string::npos)
      << second.err;
  EXPECT_EQ(count(second.err, " ran "), 0) << second.err;

  const auto forced = run("bake --progress --force " + (dir / "s.toml").string());
  EXPECT_NE(forced.err.find("lut ran (forced"), std::string::npos) << forced.err;
}

TEST(Bake, AChangedParameterRerunsExactlyTheStagesDownstream) {
  const auto dir = testing_cli::scratchDir("bake-downstream");
  const std::string scene = R"(
[material]
ex = 50
ey = 5
[normal_map.pits]
count = 40
radius = 0.05
size = 64
samples = 1
seed = 3
[lut]
delta_res = 2
h_res = 8
[outputs]
normal_map = "normal.png"
height_map = "height.exr"
lut = "lut.exr"
lut_warp = "warp.exr"
)";
  writeFile(dir / "s.toml", scene);
  ASSERT_EQ(run("bake --quiet " + (dir / "s.toml").string()).status, 0);
  const std::string lutBefore = readFile(dir / "out/lut.exr");
  const std::string warpBefore = readFile(dir / "out/warp.exr");
  // The pits change: pits reruns, both LUTs are skipped.
  writeFile(dir / "s.toml", std::regex_replace(scene, std::regex("count = 40"), "count = 41"));
  auto r = run("bake --dry-run " + (dir / "s.toml").string());
  EXPECT_NE(r.out.find("pits would run (its parameters changed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lut would skip"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lut-warp would skip"), std::string::npos) << r.out;
  ASSERT_EQ(run("bake --quiet " + (dir / "s.toml").string()).status, 0);
  EXPECT_EQ(readFile(dir / "out/lut.exr"), lutBefore);
  // The material changes: the mdf table reruns; the warp table, which does not depend
  // on the material, and the pits do not.
  writeFile(dir / "s.toml",
            std::regex_replace(std::regex_replace(scene, std::regex("count = 40"), "count = 41"),
                               std::regex("ex = 50"), "ex = 60"));
  r = run("bake --progress " + (dir / "s.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("lut ran"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pits skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lut-warp skipped"), std::string::npos) << r.err;
  EXPECT_NE(readFile(dir / "out/lut.exr"), lutBefore);
  EXPECT_EQ(readFile(dir / "out/warp.exr"), warpBefore);
  // An output edited by hand is rebuilt.
  writeFile(dir / "out/warp.exr", "not an exr");
  r = run("bake --progress " + (dir / "s.toml").string());
  EXPECT_NE(r.err.find("lut-warp ran (warp.exr was changed since the last bake"), std::string::npos)
      << r.err;
  EXPECT_EQ(readFile(dir / "out/warp.exr"), warpBefore);
}

TEST(Bake, MalformedScenesExitTwoWithTheLineAndWriteNothing) {
  const auto dir = testing_cli::scratchDir("bake-malformed");
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"[outputs]\nlut = \"a.exr\"\nlutt = \"b.exr\"\n", "s.toml:3: unknown key 'outputs.lutt'"},
      {"[outputs]\nlut = 3\n", "s.toml:2: outputs.lut = 3: expected a string"},
      {"[material]\nex = \"high\"\n[outputs]\nlut = \"a.exr\"\n",
       "s.toml:2: material.ex = \"high\": expected a number"},
      {"[outputs]\nlut = \"../escape.exr\"\n",
       "s.toml:2: outputs.lut = \"../escape.exr\" is outside the output directory"},
      {"[outputs]\nnormal_map = \"n.png\"\n",
       "s.toml:2: outputs.normal_map: the scene has no [normal_map.pits]"},
      {"[normal_map]\nfile = \"missing.png\"\n[outputs]\npreview = \"p.png\"\n",
       "missing.png does not exist"},
      {"[normal_map]\nfile = \"out/p.png\"\n[outputs]\npreview = \"p.png\"\n",
       "s.toml:4: outputs.preview names"},
      {"[outputs]\nlut = \"a.exr\"\nlut_warp = \"a.exr\"\n",
       "is written by both 'lut' and 'lut-warp'"},
      {"title = \"no outputs\"\n", "has no [outputs] table"},
      {"[outputs\nlut = \"a.exr\"\n", "s.toml:1:"},
  };
  for (const Case& c : cases) {
    writeFile(dir / "s.toml", c.text);
    const auto r = run("bake " + (dir / "s.toml").string());
    EXPECT_EQ(r.status, 2) << c.text << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.text << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.text;
    EXPECT_FALSE(fs::exists(dir / "escape.exr"));
  }
  EXPECT_EQ(run("bake " + (dir / "absent.toml").string()).status, 2);
  EXPECT_EQ(run("bake --allow-outside --dry-run " + (dir / "s.toml").string()).status, 2);
}

// A little-endian 32-bit word, for a .glb's header.
std::string u32(uint32_t v) {
  return {char(v & 0xFF), char(v >> 8 & 0xFF), char(v >> 16 & 0xFF), char(v >> 24)};
}

// Every mesh refusal is exit 2 through bake as through preview, whether the plan finds it
// (the glTF's buffer URIs) or the stage that reads the mesh (the rest).
TEST(Bake, MeshRefusalsExitTwoAsInPreview) {
  const auto dir = testing_cli::scratchDir("bake-mesh");
  const std::string vts = "vt 0 0\nvt 1 0\nvt 0 1\n";
  const std::string json = R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":)";
  const std::string glbJson = R"({"asset":{"version":"2.0"}})";
  struct Case {
    std::string file, bytes, what;
  };
  const Case cases[] = {
      {"up.gltf", json + R"("../x.bin"}]})", "leaves the glTF's directory"},
      {"empty.obj", "", "no vertex 'v' lines"},
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + vts, "no faces"},
      {"degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\n" + vts + "f 1/1 2/2 3/3\n", "degenerate"},
      {"fin.obj",
       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n" + vts +
           "f 1/1 2/2 3/3\nf 2/2 1/1 4/3\nf 1/1 2/2 5/3\n",
       "not manifold"},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + vts + "f 1/1 2/2 7/3\n",
       "line 7: f refers to v 7, past the file's 3 v"},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\n" + vts + "f 1/1 2/2 3/3\n",
       "line 2: v \"nan\" is not a finite number"},
      {"data.gltf", json + R"("data:application/octet-stream;base64,@@@@"}]})",
       "not a readable glTF file"},
      {"length.glb", "glTF" + u32(2) + u32(4096) + u32(uint32_t(glbJson.size())) + "JSON" + glbJson,
       "not a readable glTF file"},
  };
  for (const Case& c : cases) {
    writeFile(dir / c.file, c.bytes);
    writeFile(dir / "s.toml", "[render]\nsize = 32\ntechniques = [\"mdf\"]\n[geometry]\nmesh = \"" +
                                  c.file + "\"\n[outputs]\ndir = \"out\"\npreview = \"p.png\"\n");
    for (const std::string& command : {std::string("bake "), "preview --frames 0 --quiet -o " +
                                                                 (dir / "p.png").string() + " "}) {
      const auto r = run(command + (dir / "s.toml").string());
      EXPECT_EQ(r.status, 2) << c.file << ": " << command << ": " << r.err;
      EXPECT_NE(r.err.find("s.toml:5: geometry.mesh"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find((dir / c.file).string()), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(c.what), std::string::npos) << c.file << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "out" / "p.png")) << c.file;
    EXPECT_FALSE(fs::exists(dir / "p.png")) << c.file;
  }
  // --json: the failed stage in the report (the last case's: length.glb), the same status.
  const auto r = run("bake --json " + (dir / "s.toml").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["ok"], false) << r.out;
}

// Starts `mdfbake bake` and stops it with `sig` once a temporary output file appears.
int interruptDuringWrite(const fs::path& scene, const fs::path& out, int sig) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(MDFBAKE_EXE, MDFBAKE_EXE, "bake", "--quiet", "--threads=1", scene.c_str(), nullptr);
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool seen = false;
  while (!seen && std::chrono::steady_clock::now() < deadline) {
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().filename().string().find(".tmp") != std::string::npos) seen = true;
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    int status;
    if (::waitpid(pid, &status, WNOHANG) == pid) return -1;  // finished before we could stop it
  }
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(Bake, InterruptedBakeLeavesTheEarlierOutputsByteIdentical) {
  for (int sig : {SIGKILL, SIGINT}) {
    const auto dir = testing_cli::scratchDir(std::string("bake-interrupt-") + std::to_string(sig));
    writeFile(dir / "s.toml", kLutScene);
    ASSERT_EQ(run("bake --quiet " + (dir / "s.toml").string()).status, 0);
    const std::string before = readFile(dir / "out/lut.exr");
    const std::string manifest = readFile(dir / "out/manifest.json");
    // A large table: 48 x 128 = 6144² floats, 144 MiB, written for a while.
    writeFile(dir / "s.toml",
              std::regex_replace(
                  std::regex_replace(kLutScene, std::regex("delta_res = 4"), "delta_res = 48"),
                  std::regex("h_res = 8"), "h_res = 128"));
    const int status = interruptDuringWrite(dir / "s.toml", dir / "out", sig);
    ASSERT_NE(status, -1) << "the bake finished before it could be interrupted";
    EXPECT_NE(status, 0);
    EXPECT_EQ(readFile(dir / "out/lut.exr"), before) << "signal " << sig;
    // The manifest still lists the earlier table (the interrupted stage kept it).
    const auto m = nlohmann::json::parse(readFile(dir / "out/manifest.json"));
    ASSERT_EQ(m.at("outputs").size(), 1u) << m;
    EXPECT_EQ(m["outputs"][0]["xxh3_128"],
              nlohmann::json::parse(manifest)["outputs"][0]["xxh3_128"]);
    if (sig == SIGINT) {
      for (const auto& e : fs::directory_iterator(dir / "out"))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
    // The next bake clears a killed bake's temporaries of its own outputs and bakes again.
    writeFile(dir / "s.toml", kLutScene);
    ASSERT_EQ(run("bake --quiet " + (dir / "s.toml").string()).status, 0);
    for (const auto& e : fs::directory_iterator(dir / "out"))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

std::string xxh3(const fs::path& p) {
  const std::string bytes = readFile(p);
  const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)h.high64,
                (unsigned long long)h.low64);
  return buf;
}

TEST(Bake, DepfileAndManifestForASceneWithANormalMapFile) {
  const auto dir = testing_cli::scratchDir("bake-depfile");
  ASSERT_EQ(run("pits --quiet --size 32 --count 10 --radius 0.08 -o '" +
                (dir / "my nm.png").string() + "'")
                .status,
            0);
  writeFile(dir / "s.toml", R"(
[render]
size = 32
techniques = ["mdf"]
[geometry]
shape = "plane"
[normal_map]
file = "my nm.png"
[outputs]
dir = "build"
preview = "sheet.png"
)");
  const auto r = run("bake --quiet --depfile " + (dir / "s.d").string() +
                     " --depfile-target build/manifest.json " + (dir / "s.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string dep = readFile(dir / "s.d");
  EXPECT_EQ(dep.rfind("build/manifest.json:", 0), 0u) << dep;
  EXPECT_NE(dep.find("s.toml"), std::string::npos) << dep;
  EXPECT_NE(dep.find("my\\ nm.png"), std::string::npos) << dep;  // escaped space
  const std::string manifestPath = (dir / "build/manifest.json").string();
  const auto manifest = nlohmann::json::parse(readFile(manifestPath));
  int entries = 0;
  bool sheet = false;
  for (const auto& e : manifest.at("outputs")) {
    ++entries;
    const fs::path p = dir / "build" / e.at("path").get<std::string>();
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_EQ(xxh3(p), e.at("xxh3_128").get<std::string>()) << p;
    EXPECT_EQ(e.at("stage"), "preview");
    sheet = sheet || e.at("path") == "sheet.png";
  }
  EXPECT_TRUE(sheet) << manifest;
  EXPECT_EQ(entries, 3) << manifest;  // the sheet and the technique's EXR and PNG
  // Changing the input file reruns the preview.
  ASSERT_EQ(run("pits --quiet --size 32 --count 11 --radius 0.08 -o '" +
                (dir / "my nm.png").string() + "'")
                .status,
            0);
  const auto again = run("bake --dry-run " + (dir / "s.toml").string());
  EXPECT_NE(again.out.find("preview would run (../my nm.png changed)"), std::string::npos)
      << again.out;
}

TEST(Bake, SeveralScenesInParallelOneFailing) {
  const auto dir = testing_cli::scratchDir("bake-jobs");
  writeFile(dir / "a.toml", kLutScene);
  writeFile(dir / "b.toml", std::regex_replace(kLutScene, std::regex("\"out\""), "\"out-b\""));
  writeFile(dir / "bad.toml", "[outputs]\nlut = 1\n");
  const auto r = run("bake --quiet --jobs 2 " + (dir / "a.toml").string() + " " +
                     (dir / "bad.toml").string() + " " + (dir / "b.toml").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("bad.toml:2: outputs.lut = 1: expected a string"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 of 3 scenes failed"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/lut.exr"));
  EXPECT_TRUE(fs::exists(dir / "out-b/lut.exr"));
}

}  // namespace

namespace {

TEST(Bake, EveryDocumentedFigureSceneMakesAPlan) {
  int scenes = 0;
  for (const auto& e : fs::directory_iterator(fs::path(MDF_SOURCE_DIR) / "docs/scenes")) {
    if (e.path().extension() != ".toml") continue;
    ++scenes;
    const auto r = run("bake --dry-run " + e.path().string());
    EXPECT_EQ(r.status, 0) << e.path() << ": " << r.err;
    EXPECT_NE(r.out.find("preview would run"), std::string::npos) << e.path() << ": " << r.out;
  }
  EXPECT_EQ(scenes, 7);  // default, figures 3, 5, 10, 11, 12, 13
}

}  // namespace

namespace {

TEST(Bake, ReferenceStageWritesRadianceAndVarianceOnce) {
  const auto dir = testing_cli::scratchDir("bake-reference");
  writeFile(dir / "s.toml", R"(
[render]
size = 16
[geometry]
shape = "plane"
rotation = [-60, 0, 0]
[normal_map.pits]
count = 6
radius = 0.1
size = 32
samples = 2
[outputs]
reference = "ref.exr"
)");
  const auto first = run("bake --progress " + (dir / "s.toml").string());
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_TRUE(fs::exists(dir / "out/ref.exr"));
  EXPECT_TRUE(fs::exists(dir / "out/ref.variance.exr"));
  EXPECT_EQ(count(first.err, " ran "), 1) << first.err;  // no pits, lut or preview stage
  const auto second = run("bake --progress " + (dir / "s.toml").string());
  EXPECT_NE(second.err.find("reference skipped"), std::string::npos) << second.err;
}

}  // namespace
