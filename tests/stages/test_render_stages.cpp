// libbake's preview, reference and report stages (bake/preview.h, reference.h, report.h):
// every flag of their subcommands is a declared parameter with a scene key and the other
// way round; a scene table and the same flags give the same request; the reference's
// files are byte-identical across runs, thread counts and directories; the preview times
// nothing unless a cost table is asked for; the report reuses a matching reference and
// traces when it does not match; the filtered techniques read the surface's sub-texel
// moments, beside the pits stage's file too.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "bake/assets.h"
#include "bake/overrides.h"
#include "bake/preview.h"
#include "bake/reference.h"
#include "bake/report.h"
#include "oiio/image_io.h"
#include "params_cli.h"
#include "scene/scene.h"

namespace fs = std::filesystem;

namespace {

// Records what a stage reports.
class RecordingProgress final : public bake::Progress {
 public:
  std::vector<std::string> steps, notes;
  void step(std::string_view name) override { steps.emplace_back(name); }
  bool update(double) override { return true; }
  void note(std::string_view message) override { notes.emplace_back(message); }
  bool traced() const {
    for (const std::string& s : steps)
      if (s.rfind("tracing", 0) == 0) return true;
    return false;
  }
};

// The options that are not parameters: output and input paths, the scene choice, output
// style, threads.
const std::set<std::string> kNotParameters = {
    "--help",    "--version", "--output",      "--quiet",    "--json",
    "--threads", "--scene",   "--print-scene", "--variance", "--reference"};

// "--flag" -> what its help names after "scene: " ("[preview] size", "material.ex").
std::map<std::string, std::string> flagsOf(const std::string& command) {
  const auto r = testing_cli::run(command + " --help");
  EXPECT_EQ(r.status, 0) << command;
  std::map<std::string, std::string> flags;
  const std::regex option(R"(^  (?:-[a-z],)?(--[a-z][a-z0-9-]*))");
  const std::regex key(R"(scene: (\[[a-z0-9_.]+\] [a-z0-9_]+|[a-z0-9_.]+)\))");
  std::istringstream in(r.out);
  std::string line, current;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, option)) {
      current = m[1];
      flags[current] = "";
    }
    if (!current.empty() && std::regex_search(line, m, key)) flags[current] = m[1];
  }
  return flags;
}

template <class R>
void expectTableAndOverridesAreTheFlags(const std::string& command,
                                        const scene::ParamTable<R>& table,
                                        const bake::OverrideTable* overrides) {
  const auto flags = flagsOf(command);
  std::set<std::string> declared;
  for (const auto& p : table.params()) {
    declared.insert(p.info.flag());
    ASSERT_TRUE(flags.count(p.info.flag())) << command << ": " << p.info.name << " has no flag";
    EXPECT_EQ(flags.at(p.info.flag()), "[" + table.table() + "] " + p.info.name) << command;
  }
  if (overrides)
    for (const bake::SceneOverride& o : *overrides) {
      declared.insert(o.info.flag());
      ASSERT_TRUE(flags.count(o.info.flag())) << command << ": " << o.key << " has no flag";
      EXPECT_EQ(flags.at(o.info.flag()), o.key) << command;
      // The key is one the scene reader knows: a value of any type may be wrong, the key not.
      const auto dot = o.key.rfind('.');
      const std::string text =
          "[" + o.key.substr(0, dot) + "]\n" + o.key.substr(dot + 1) + " = \"?\"\n";
      try {
        (void)scene::parseScene(text, "probe.toml", ".");
      } catch (const std::exception& e) {
        EXPECT_EQ(std::string(e.what()).find("unknown key"), std::string::npos)
            << o.key << ": " << e.what();
      }
    }
  for (const auto& [flag, key] : flags) {
    if (kNotParameters.count(flag)) continue;
    EXPECT_TRUE(declared.count(flag)) << command << " " << flag << " is not a declared parameter";
    EXPECT_FALSE(key.empty()) << command << " " << flag << " names no scene key";
  }
}

TEST(StageTables, EveryFlagIsAParameterWithASceneKeyAndBack) {
  expectTableAndOverridesAreTheFlags("preview", bake::previewTable(), &bake::previewOverrides());
  expectTableAndOverridesAreTheFlags("reference", bake::referenceTable(),
                                     &bake::referenceOverrides());
  expectTableAndOverridesAreTheFlags("report", bake::reportTable(), nullptr);
}

// The request a scene's table gives and the one the same values as flags give.
template <class R>
void expectSceneAndFlagsAgree(const scene::ParamTable<R>& table, const std::string& toml,
                              std::vector<std::string> args) {
  const scene::Scene fromFile = scene::parseScene(toml, "scene.toml", ".");
  const R a = bake::stageParams(table, fromFile);
  CLI::App app;
  R flags;
  std::set<std::string> given;
  cli::addParams(app, table, flags, &given);
  args.insert(args.begin(), "test");
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  app.parse(int(argv.size()), argv.data());
  const R b = bake::stageParams(table, scene::parseScene("", "empty.toml", "."), flags, given);
  EXPECT_EQ(table.key(a), table.key(b));
  EXPECT_NE(table.key(a), table.key(R{})) << "the values are not the defaults";
  // The flag wins over the scene's table.
  const R c = bake::stageParams(table, fromFile, flags, given);
  EXPECT_EQ(table.key(c), table.key(b));
}

TEST(StageTables, SceneTableAndFlagGiveTheSameRequest) {
  expectSceneAndFlagsAgree(bake::previewTable(),
                           "[preview]\nsize = 64\nframes = 3\nwarmup = 0\ngl = \"osmesa\"\n"
                           "techniques = \"mdf,aniso\"\n",
                           {"--size", "64", "--frames", "3", "--warmup", "0", "--gl", "osmesa",
                            "--techniques", "mdf,aniso"});
  expectSceneAndFlagsAgree(
      bake::referenceTable(),
      "[reference]\nsize = 24\nspp = 8\ncells = 50\nseed = 7\n"
      "no_shadows = true\n",
      {"--size", "24", "--spp", "8", "--cells", "50", "--seed", "7", "--no-shadows"});
  expectSceneAndFlagsAgree(
      bake::reportTable(),
      "[report]\nsize = 32\nspp = 4\nsupersample = 2\nframes = 2\n"
      "lut_resolutions = \"4x16,8x32\"\ntechniques = \"mdf\"\n"
      "no_stability = true\nno_convergence = true\nbudgets = [1.0, 2.5]\ntimer = \"cpu\"\n",
      {"--size", "32", "--spp", "4", "--supersample", "2", "--frames", "2", "--lut-resolutions",
       "4x16,8x32", "--techniques", "mdf", "--no-stability", "--no-convergence", "--budgets",
       "1,2.5", "--timer", "cpu"});
}

TEST(StageTables, ABadSceneValueNamesItsLine) {
  const scene::Scene s = scene::parseScene("[report]\nsize = 4\n", "bad.toml", ".");
  try {
    (void)bake::stageParams(bake::reportTable(), s);
    FAIL() << "size 4 accepted";
  } catch (const scene::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2: report.size"), std::string::npos) << e.what();
  }
}

// A plane with a few large pits, or none (kFlat).
const std::string kPlane = R"toml(title = "stages"
[geometry]
shape = "plane"
size = 2.0
rotation = [-55, 0, 0]
[camera]
position = [0, 0, 2.6]
fov = 40
[[light]]
direction = [0.0, 0.55, 0.8]
intensity = 3.0
)toml";
const std::string kPits = R"toml([normal_map]
tiling = 1
[normal_map.pits]
count = 20
radius = 0.08
size = 64
seed = 3
)toml";

TEST(ReferenceStage, BytesIdenticalAcrossRunsThreadsAndDirectories) {
  const fs::path root = testing_cli::scratchDir("stages-bytes");
  std::vector<fs::path> outputs;
  int k = 0;
  for (const char* threads : {"1", "2", "2"}) {
    const fs::path dir = root / ("dir" + std::to_string(k++)) / "nested";
    fs::create_directories(dir);
    std::ofstream(dir / "scene.toml") << kPlane + kPits;
    const auto r = testing_cli::run("reference " + (dir / "scene.toml").string() + " -o " +
                                    (dir / "ref.exr").string() +
                                    " --size 24 --spp 4 --quiet --threads " + threads);
    ASSERT_EQ(r.status, 0) << r.err;
    outputs.push_back(dir);
  }
  for (const char* f : {"ref.exr", "ref.variance.exr"}) {
    const std::string first = testing_cli::readFile(outputs[0] / f);
    ASSERT_FALSE(first.empty());
    EXPECT_EQ(first.find("Seconds"), std::string::npos) << "a timing in " << f;
    EXPECT_EQ(first.find(root.string()), std::string::npos) << "a path in " << f;
    for (size_t i = 1; i < outputs.size(); ++i)
      EXPECT_TRUE(first == testing_cli::readFile(outputs[i] / f)) << f << " differs in " << i;
  }
}

bake::PreviewRequest smallPreview(const fs::path& dir) {
  bake::PreviewRequest rq;
  rq.scene = scene::builtinScene("fig10");
  rq.params.size = 48;
  rq.params.techniques = "mdf,aniso";
  rq.params.frames = 40;
  rq.params.warmup = 2;
  rq.sheet = dir / "sheet.png";
  return rq;
}

TEST(PreviewStage, OutputsKnownBeforeAndNoTimingWithoutACostTable) {
  const fs::path dir = testing_cli::scratchDir("stages-preview");
  bake::PreviewRequest rq = smallPreview(dir / "plain");
  const std::vector<fs::path> expected = bake::outputsOf(rq);
  ASSERT_EQ(expected.size(), 5u);  // the sheet, two techniques' EXR and PNG
  EXPECT_EQ(expected[1], dir / "plain" / "sheet_mdf.exr");
  RecordingProgress plain;
  const bake::StageResult a = bake::runPreview(rq, plain);
  EXPECT_EQ(a.summary["frames"], 0);
  EXPECT_TRUE(a.summary["timing"].empty());
  EXPECT_EQ(std::count(plain.steps.begin(), plain.steps.end(), "timing"), 0);
  std::set<fs::path> wrote(a.wrote.begin(), a.wrote.end());
  EXPECT_EQ(wrote, std::set<fs::path>(expected.begin(), expected.end()));
  for (const fs::path& f : expected) EXPECT_TRUE(fs::exists(f)) << f;

  bake::PreviewRequest timed = smallPreview(dir / "timed");
  timed.costTable = dir / "timed" / "cost.json";
  RecordingProgress withCost;
  const bake::StageResult b = bake::runPreview(timed, withCost);
  EXPECT_EQ(b.summary["frames"], 40);
  EXPECT_EQ(std::count(withCost.steps.begin(), withCost.steps.end(), "timing"), 1);
  const nlohmann::json cost = nlohmann::json::parse(testing_cli::readFile(timed.costTable));
  ASSERT_EQ(cost["timing"].size(), 3u);  // gouraud, the baseline, then mdf and aniso
  EXPECT_EQ(cost["timing"][0]["technique"], "gouraud");
  EXPECT_EQ(testing_cli::readFile(timed.costTable).find(dir.string()), std::string::npos)
      << "a path in the cost table";
  // The sheet does not depend on the timing: the same bytes with and without it.
  EXPECT_TRUE(testing_cli::readFile(rq.sheet) == testing_cli::readFile(timed.sheet));
}

TEST(PreviewStage, BadRequestsAreInputErrors) {
  const fs::path dir = testing_cli::scratchDir("stages-preview-bad");
  bake::PreviewRequest rq = smallPreview(dir);
  rq.sheet = dir / "sheet.bmp";
  EXPECT_THROW(bake::validate(rq), bake::InputError);
  rq = smallPreview(dir);
  rq.costTable = rq.sheet;  // not .json, and the sheet's own name
  EXPECT_THROW(bake::validate(rq), bake::InputError);
  rq = smallPreview(dir);
  rq.sheet = dir / "x.png";
  rq.costTable = dir / "x_mdf.json";
  EXPECT_NO_THROW(bake::validate(rq));
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

bake::ReportRequest smallReport(const scene::Scene& s, const fs::path& dir) {
  bake::ReportRequest rq;
  rq.scene = s;
  rq.params.size = 24;
  rq.params.spp = 4;
  rq.params.supersample = 1;
  rq.params.frames = 1;
  rq.params.techniques = "aniso";
  rq.params.noConvergence = true;
  rq.params.noStability = true;
  rq.dir = dir;
  return rq;
}

TEST(ReportStage, ReusesAMatchingReferenceAndTracesOtherwise) {
  const fs::path dir = testing_cli::scratchDir("stages-report");
  const scene::Scene flat = scene::parseScene(kPlane, "flat.toml", dir);
  bake::ReferenceRequest ref;
  ref.scene = flat;
  ref.params.size = 24;
  ref.params.spp = 4;
  ref.output = dir / "ref.exr";
  EXPECT_EQ(bake::referenceTable().key(ref.params),
            bake::referenceTable().key(bake::reportReference(smallReport(flat, dir).params)));
  RecordingProgress traced;
  (void)bake::runReference(ref, traced);
  EXPECT_TRUE(traced.traced());

  bake::ReportRequest rq = smallReport(flat, dir / "report");
  rq.referenceExr = ref.output;
  RecordingProgress reused;
  const bake::StageResult r = bake::runReport(rq, reused);
  EXPECT_FALSE(reused.traced()) << "a second trace";
  EXPECT_TRUE(r.summary["referenceReused"].get<bool>());
  EXPECT_NE(std::find(r.read.begin(), r.read.end(), ref.output), r.read.end());
  for (const fs::path& f : bake::outputsOf(rq)) EXPECT_TRUE(fs::exists(f)) << f;

  // Another spp: the given reference does not match; traced, with a note saying why.
  rq.params.spp = 8;
  rq.dir = dir / "report8";
  RecordingProgress other;
  const bake::StageResult r8 = bake::runReport(rq, other);
  EXPECT_TRUE(other.traced());
  EXPECT_FALSE(r8.summary["referenceReused"].get<bool>());
  ASSERT_FALSE(other.notes.empty());
  EXPECT_NE(other.notes[0].find("not used"), std::string::npos) << other.notes[0];
}

}  // namespace

// gltf-aniso in a bake that exports the glTF maps shades them per texel (what an engine
// loading the glTF shows); without them it shades the material's exponents. The pits
// widen the lobe where they are, so the two images part there and agree on the flat
// metal between them, where the maps hold the material's own lobe (to the rounding of
// 16-bit PNGs, gltf_bits = 16; 8 bits round α by up to 1.2% at this lobe, MATH.md 10.6).
// fit = "plain": the engine fit moves the flat texels too, for the engine's mips (MATH.md
// 17.6); what is tested here is the reading of the maps.
TEST(PreviewStage, GltfAnisoInABakeReadsTheExportedMaps) {
  const fs::path dir = testing_cli::scratchDir("stages-preview-gltf-maps");
  const std::string scene = R"(title = "gltf maps"
[render]
size = 96
techniques = ["gltf-aniso"]
[geometry]
shape = "plane"
[camera]
fov = 40
[material]
ex = 200
ey = 10
[[light]]
direction = [0.3, 0.5, 1]
intensity = 2
[normal_map]
tiling = 2
[normal_map.pits]
count = 30
radius = 0.05
depth = 0.6
size = 128
samples = 4
seed = 5
[preview]
frames = 0
[export]
gltf_bits = 16
fit = "plain"
[outputs]
normal_map = "n.png"
preview = "p.png"
)";
  std::ofstream(dir / "plain.toml") << scene << "dir = \"plain\"\n";
  std::ofstream(dir / "maps.toml") << scene
                                   << "dir = \"maps\"\nroughness_map = \"r.png\"\n"
                                      "anisotropy_map = \"a.png\"\n";
  auto previewSummary = [&](const char* file) {
    const auto r = testing_cli::run("bake --json " + (dir / file).string());
    EXPECT_EQ(r.status, 0) << r.err;
    const nlohmann::json doc = nlohmann::json::parse(r.out);  // kept alive for the loop
    for (const nlohmann::json& s : doc["stages"])
      if (s["stage"] == "preview") return s["summary"];
    ADD_FAILURE() << "no preview stage in " << r.out;
    return nlohmann::json();
  };
  EXPECT_EQ(previewSummary("plain.toml")["gltfMaps"], false);
  EXPECT_EQ(previewSummary("maps.toml")["gltfMaps"], true);
  const render::FloatImage plain = render::readImage(dir / "plain" / "p_gltf-aniso.exr");
  const render::FloatImage maps = render::readImage(dir / "maps" / "p_gltf-aniso.exr");
  ASSERT_EQ(plain.pixels.size(), maps.pixels.size());
  float peak = 0;
  for (float x : plain.pixels) peak = std::max(peak, x);
  std::vector<double> rel;
  for (size_t p = 0; p < plain.pixels.size(); p += size_t(plain.channels)) {
    double a = 0, b = 0;
    for (int c = 0; c < 3; ++c) {
      a += plain.pixels[p + size_t(c)];
      b += maps.pixels[p + size_t(c)];
    }
    rel.push_back(std::abs(a - b) / std::max(a, 1e-3 * peak));
  }
  std::sort(rel.begin(), rel.end());
  auto at = [&](double q) { return rel[size_t(q * double(rel.size() - 1))]; };
  std::printf("[gltf maps] relative difference: median %.3g, 90th %.3g, 99th %.3g\n", at(0.5),
              at(0.9), at(0.99));
  // Measured: median 2.7e-5 (16-bit PNGs round the flat texels' own lobe), 90th 0.30.
  EXPECT_LE(at(0.5), 1e-3);
  EXPECT_GE(at(0.9), 0.05);
}

// The filtered techniques' moments (MATH.md 16) are the surface's sub-texel ones: drawn
// beside the normals, in their convention (the mean slope along the texel's normal), with
// a spread inside the pits' texels and none on the flat ground.
TEST(SceneAssets, TheMomentsAreTheSurfacesSubTexelMoments) {
  const scene::Scene s = scene::parseScene(kPlane + kPits, "pits.toml", ".");
  EXPECT_FALSE(bake::loadSceneAssets(s).slopeMoments);
  const bake::SceneAssets a = bake::loadSceneAssets(s, {true, false, true});
  ASSERT_TRUE(a.normalMap && a.slopeMoments);
  const render::FloatImage& n = *a.normalMap;
  const render::FloatImage& m = *a.slopeMoments;
  ASSERT_EQ(m.channels, 5);
  ASSERT_EQ(m.width, n.width);
  ASSERT_EQ(m.height, n.height);
  size_t flat = 0, tilted = 0, along = 0, spread = 0;
  for (size_t p = 0; p < size_t(n.width) * n.height; ++p) {
    const float* c = &n.pixels[3 * p];
    const float* e = &m.pixels[5 * p];
    const double nx = 2.0 * c[0] - 1, ny = 2.0 * c[1] - 1, nz = 2.0 * c[2] - 1;
    if (c[0] == 0.5f && c[1] == 0.5f && c[2] == 1.0f) {
      ++flat;
      for (int k = 0; k < 5; ++k) EXPECT_EQ(e[k], 0.0f) << "texel " << p << " moment " << k;
      continue;
    }
    const double sx = nx / nz, sy = ny / nz;
    if (std::hypot(sx, sy) < 0.05) continue;
    ++tilted;
    along += (sx * e[0] + sy * e[1]) / (std::hypot(sx, sy) * std::hypot(e[0], e[1])) > 0.9;
    spread += e[2] - e[0] * e[0] + e[3] - e[1] * e[1] > 1e-3;
  }
  EXPECT_GT(flat, 0u);
  ASSERT_GT(tilted, 100u);
  EXPECT_GE(double(along), 0.99 * double(tilted));
  EXPECT_GE(double(spread), 0.5 * double(tilted));
}

// A bake whose preview reads the pits stage's file shades its filtered techniques with
// the surface's moments, as the preview drawing the surface itself does: the same image.
TEST(PreviewStage, FilteredBesideThePitsStagesFileReadsTheSurfacesMoments) {
  const fs::path dir = testing_cli::scratchDir("stages-preview-moments");
  const std::string scene = kPlane + kPits +
                            "[render]\nsize = 48\ntechniques = [\"frame\"]\n"
                            "filter = \"moments\"\n[preview]\nframes = 0\n";
  std::ofstream(dir / "bake.toml") << scene
                                   << "[outputs]\ndir = \"bake\"\nnormal_map = \"n.png\"\n"
                                      "preview = \"p.png\"\n";
  const auto r = testing_cli::run("bake --quiet " + (dir / "bake.toml").string());
  ASSERT_EQ(r.status, 0) << r.err;
  bake::PreviewRequest rq;
  rq.scene = scene::parseScene(scene, "own.toml", dir.string());
  rq.sheet = dir / "own" / "p.png";
  RecordingProgress progress;
  bake::runPreview(rq, progress);
  const render::FloatImage own = render::readImage(dir / "own" / "p_frame_moments.exr");
  const render::FloatImage baked = render::readImage(dir / "bake" / "p_frame_moments.exr");
  ASSERT_EQ(own.pixels.size(), baked.pixels.size());
  float peak = 0, worst = 0;
  for (size_t k = 0; k < own.pixels.size(); ++k) {
    peak = std::max(peak, own.pixels[k]);
    worst = std::max(worst, std::abs(own.pixels[k] - baked.pixels[k]));
  }
  EXPECT_GT(peak, 0.0f);
  EXPECT_LE(worst, 1e-6f * peak);
}
