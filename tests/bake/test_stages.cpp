// The pits and lut stages as library functions (bake/pits.h, bake/lut.h) and their
// parameter tables (scene/pits_params.h, lut_params.h): every flag is a table key and
// the other way round, a scene and the flags give the same content key and the same
// bytes, scene errors name file, line and key, outputs are byte-identical across thread
// counts and directories, the moments are what their channel names say.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <atomic>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "../cli/cli_harness.h"
#include "bake/lut.h"
#include "bake/pits.h"
#include "oiio/image_io.h"
#include "scene/scene.h"
#include "scratch/raster.h"

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::run;

namespace {

// The long options a subcommand's --help lists.
std::set<std::string> helpOptions(const std::string& sub) {
  const auto r = run(sub + " --help");
  EXPECT_EQ(r.status, 0) << r.err;
  std::set<std::string> names;
  const std::regex re("^\\s+(-[a-z], )?(--[a-z][a-z0-9-]*)");
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re)) names.insert(m[2]);
  }
  return names;
}

template <class R>
std::set<std::string> tableFlags(const scene::ParamTable<R>& table) {
  std::set<std::string> out;
  for (const auto& p : table.params()) out.insert(p.info.flag());
  return out;
}

std::set<std::string> minus(std::set<std::string> a, const std::set<std::string>& b) {
  for (const auto& x : b) a.erase(x);
  return a;
}

TEST(Stages, EveryParameterFlagIsATableKeyAndTheOtherWayRound) {
  const std::set<std::string> pitsCliOnly = {"--help",  "--version", "--output",  "--height",
                                             "--ids",   "--mask",    "--moments", "--threads",
                                             "--quiet", "--json"};
  const auto pits = helpOptions("pits");
  ASSERT_GT(pits.size(), 20u);
  EXPECT_EQ(minus(pits, pitsCliOnly), tableFlags(scene::pitsTable()));
  const std::set<std::string> lutCliOnly = {
      "--help", "--version", "--output",          "--threads",       "--quiet",          "--json",
      "--seed", "--report",  "--lut-resolutions", "--report-points", "--report-max-tilt"};
  const auto lut = helpOptions("lut");
  EXPECT_EQ(minus(lut, lutCliOnly), tableFlags(scene::lutTable()));
  EXPECT_EQ(scene::pitsTable().table(), "normal_map.pits");
  EXPECT_EQ(scene::lutTable().table(), "lut");
}

// The man page's SCENE FILES entries of [normal_map.pits] and [lut] name every key the
// tables read.
TEST(Stages, TheManPageListsEverySceneKeyOfTheTables) {
  const std::string man = std::regex_replace(readFile(fs::path(MDF_SOURCE_DIR) / "man/mdfbake.1"),
                                             std::regex(R"(\\-)"), "-");
  const auto entry = [&](const std::string& header) {
    const auto at = man.find(".B " + header + "\ngenerated in place");
    const auto lut = man.find(".B " + header + "\nvariant");
    const auto start = at != std::string::npos ? at : lut;
    EXPECT_NE(start, std::string::npos) << header;
    return start == std::string::npos ? std::string()
                                      : man.substr(start, man.find(".TP", start) - start);
  };
  const std::string pits = entry("[normal_map.pits]");
  for (const auto& p : scene::pitsTable().params())
    EXPECT_NE(pits.find(p.info.name), std::string::npos) << p.info.name;
  const std::string lut = entry("[lut]");
  for (const auto& p : scene::lutTable().params())
    if (scene::lutKeyElsewhere(p.info.name).empty()) {
      EXPECT_NE(lut.find(p.info.name), std::string::npos) << p.info.name;
    }
}

// The same parameters from a scene and from flags: the same content key, the same bytes.
TEST(Stages, SceneAndFlagsGiveTheSameKeyAndTheSameFiles) {
  const fs::path dir = testing_cli::scratchDir("stages-scene-flags");
  const std::string flags =
      "--size 48x40 --count 30 --radius 0.01:0.04 --radius-dist log-uniform --depth 0.5:1 "
      "--stretch 1:3 --angle 10 --jitter 5 --samples 2 --seed 9 --convention directx --bits 8";
  ASSERT_EQ(run("pits --quiet " + flags + " -o " + (dir / "flags.png").string() + " --height " +
                (dir / "flags_h.exr").string())
                .status,
            0);
  const scene::Scene s = scene::parseScene(R"([normal_map.pits]
size = "48x40"
count = 30
radius = [0.01, 0.04]
radius_dist = "log-uniform"
depth = "0.5:1"
stretch = [1, 3]
angle = 10
jitter = 5
samples = 2
seed = 9
convention = "directx"
bits = 8
)",
                                           "s.toml", dir);
  ASSERT_TRUE(s.pits);
  bake::PitsRequest request;
  request.pits = s.pits->resolved;
  request.normalMap = dir / "scene.png";
  request.height = dir / "scene_h.exr";
  bake::runPits(request, bake::Progress::none());
  EXPECT_EQ(readFile(dir / "scene.png"), readFile(dir / "flags.png"));
  EXPECT_EQ(readFile(dir / "scene_h.exr"), readFile(dir / "flags_h.exr"));
  EXPECT_FALSE(readFile(dir / "scene.png").empty());

  // The flags through the table, as cli/params_cli.h sets them.
  const auto& table = scene::pitsTable();
  scene::PitsParams fromFlags;
  std::set<std::string> given;
  std::istringstream words(flags);
  std::string flag, value;
  while (words >> flag >> value) {
    std::string name = flag.substr(2);
    for (char& c : name)
      if (c == '-') c = '_';
    const auto* p = table.find(name);
    ASSERT_NE(p, nullptr) << flag;
    table.setText(fromFlags, *p, value);
    given.insert(name);
  }
  EXPECT_EQ(given, s.pits->given);
  EXPECT_EQ(table.key(scene::resolvePits(fromFlags, given).params),
            table.key(s.pits->resolved.params));
  // The scene holds the ranges typed, as written.
  EXPECT_EQ(s.pits->params.radius, (scene::ParamRange{0.01, 0.04, false}));
  EXPECT_EQ(s.pits->params.jitter, scene::ParamRange::fixed(5));
  EXPECT_EQ(s.pits->where.at("radius").line, 4);
  EXPECT_EQ(s.pits->where.at("radius").key, "normal_map.pits.radius");
  // A change of one parameter changes the key.
  fromFlags.seed = 10;
  EXPECT_NE(table.key(fromFlags), table.key(s.pits->params));
}

// A preset in a scene fills the keys the scene does not give, as on the command line.
TEST(Stages, APresetInASceneIsThePresetOfTheFlags) {
  const fs::path dir = testing_cli::scratchDir("stages-preset");
  ASSERT_EQ(
      run("pits --quiet --preset fig9d --size 64 --count 12 -o " + (dir / "flags.png").string())
          .status,
      0);
  const scene::Scene s = scene::parseScene(
      "[normal_map.pits]\npreset = \"fig9d\"\nsize = 64\ncount = 12\n", "s.toml", dir);
  bake::PitsRequest request;
  request.pits = s.pits->resolved;
  request.normalMap = dir / "scene.png";
  bake::runPits(request, bake::Progress::none());
  EXPECT_EQ(readFile(dir / "scene.png"), readFile(dir / "flags.png"));
  const scene::ResolvedPits& r = request.pits;
  EXPECT_EQ(r.params.orientation, "brushed");  // the preset's
  EXPECT_EQ(scene::detail::toText(r.params.stretch), "3:6");
  EXPECT_EQ(r.width, 64);  // the scene's
  EXPECT_EQ(r.generate.count, 12u);
}

std::string sceneError(const std::string& text) {
  try {
    scene::parseScene(text, "s.toml", ".");
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Stages, BadSceneValuesNameFileLineKeyAndWhatIsAllowed) {
  const std::string head = "[normal_map]\ntiling = 1\n[normal_map.pits]\ncount = 10\n";
  struct Case {
    std::string body, says;
  };
  const Case cases[] = {
      {"radius = 0.3\nstretch = 2\n",
       "s.toml:5: normal_map.pits.radius = 0.3: a pit must fit in half a tile (radius * stretch = "
       "0.3 * 2 = 0.6; must be < 0.5)"},
      {"orientation = \"sideways\"\n",
       "s.toml:5: normal_map.pits.orientation = \"sideways\": must be one of random, brushed"},
      {"radius = [0.04, 0.01]\n",
       "s.toml:5: normal_map.pits.radius = [0.04, 0.01]: the range is "
       "reversed"},
      {"samples = 20\n", "s.toml:5: normal_map.pits.samples = 20: give N or NxN"},
      {"bits = 12\n", "s.toml:5: normal_map.pits.bits = 12: must be 8 or 16"},
      {"orientation = \"random\"\nangle = 30\n",
       "s.toml:6: normal_map.pits.angle = 30: angle and jitter need orientation brushed"},
      {"coverage = 0.5\n", "s.toml:5: normal_map.pits.coverage = 0.5: give count or coverage"},
      {"count = -1\n", "must be an integer in [0, 10000000]"},
  };
  for (const Case& c : cases) {
    const std::string text = head + c.body;
    const std::string e = sceneError(c.body.rfind("count", 0) == 0
                                         ? "[normal_map]\ntiling = 1\n[normal_map.pits]\n" + c.body
                                         : text);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.body << ": " << e;
  }
  // An unknown key lists the table's real keys.
  const std::string unknown = sceneError(head + "radius_mean = 0.01\n");
  EXPECT_NE(unknown.find("s.toml:5: unknown key 'normal_map.pits.radius_mean'"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("known keys of [normal_map.pits]: " + scene::pitsTable().knownKeys()),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("relax_iterations"), std::string::npos) << unknown;
  // The keys that radius = [A, B] replaced are refused naming it.
  const std::string old = sceneError(head + "radius_min = 0.01\n");
  EXPECT_NE(old.find("s.toml:5: normal_map.pits.radius_min = 0.01: replaced by one key, radius = "
                     "[A, B]"),
            std::string::npos)
      << old;
  // [lut]: the table's keys but ex, ey and content, and the files.
  const std::string lutUnknown = sceneError("[lut]\nresolution = 4\n");
  EXPECT_NE(lutUnknown.find("s.toml:2: unknown key 'lut.resolution' (known keys of [lut]: "
                            "variant, delta_res, h_res, half, compression, mdf_file, warp_file)"),
            std::string::npos)
      << lutUnknown;
  EXPECT_NE(sceneError("[lut]\nex = 4\n")
                .find("s.toml:2: lut.ex: in a scene it comes from "
                      "[material] ex"),
            std::string::npos);
  EXPECT_NE(sceneError("[lut]\ndelta_res = 0\n")
                .find("s.toml:2: lut.delta_res = 0: must be an "
                      "integer in [1, 32768]"),
            std::string::npos);
  EXPECT_NE(sceneError("[lut]\ndelta_res = 1024\nh_res = 64\n")
                .find("s.toml:2: lut.delta_res = "
                      "1024: M x N"),
            std::string::npos);
  // Two conventions that disagree.
  EXPECT_NE(sceneError("[normal_map]\nconvention = \"directx\"\n[normal_map.pits]\nconvention = "
                       "\"opengl\"\n")
                .find("give one convention"),
            std::string::npos);
}

TEST(Stages, TheSceneReadsTheLutTableWithTheMaterialsExponents) {
  const scene::Scene s = scene::parseScene(
      "[material]\nex = 77\ney = 7\n[lut]\nvariant = \"mobius\"\ndelta_res = 4\nh_res = 8\nhalf = "
      "true\n",
      "s.toml", ".");
  const scene::LutParams mdf = scene::lutParamsOf(s, mdf::LutContent::Mdf);
  EXPECT_EQ(mdf.ex, 77);
  EXPECT_EQ(mdf.ey, 7);
  EXPECT_EQ(mdf.variant, "mobius");
  EXPECT_EQ(mdf.deltaRes, 4);
  EXPECT_TRUE(mdf.half);
  const scene::LutParams warp = scene::lutParamsOf(s, mdf::LutContent::Warp);
  EXPECT_EQ(warp.content, "warp");
  // The warp depends on neither the lobe nor the variant: its key does not follow them.
  scene::Scene other = s;
  other.ex = 5;
  other.lut.variant = "mdf";
  EXPECT_EQ(scene::lutTable().key(warp),
            scene::lutTable().key(scene::lutParamsOf(other, mdf::LutContent::Warp)));
  EXPECT_NE(scene::lutTable().key(mdf),
            scene::lutTable().key(scene::lutParamsOf(other, mdf::LutContent::Mdf)));
}

// Every output kind: the same bytes with 1 and 2 threads and in two directories.
TEST(Stages, ByteIdenticalAcrossThreadCountsAndDirectories) {
  const fs::path root = testing_cli::scratchDir("stages-identical");
  const std::string pits =
      "pits --quiet --size 64 --count 40 --radius 0.01:0.05 --stretch 1:3 --seed 5 --placement "
      "blue-noise";
  const char* files[] = {"n.png", "h.exr", "i.exr", "m.exr", "k.tif", "l.exr", "w.exr"};
  const fs::path dirs[] = {root / "a" / "1", root / "a" / "2", root / "another directory" / "1"};
  const char* threads[] = {"1", "2", "1"};
  for (int k = 0; k < 3; ++k) {
    const fs::path& d = dirs[k];
    fs::create_directories(d);
    const std::string t = std::string(" --threads ") + threads[k];
    auto q = [&](const char* f) { return "'" + (d / f).string() + "'"; };
    ASSERT_EQ(run(pits + t + " -o " + q("n.png") + " --height " + q("h.exr") + " --ids " +
                  q("i.exr") + " --moments " + q("m.exr") + " --mask " + q("k.tif"))
                  .status,
              0);
    ASSERT_EQ(run("lut --quiet --delta-res 4 --h-res 16" + t + " -o " + q("l.exr")).status, 0);
    ASSERT_EQ(
        run("lut --quiet --content warp --delta-res 4 --h-res 16" + t + " -o " + q("w.exr")).status,
        0);
  }
  for (const char* f : files) {
    const std::string a = readFile(dirs[0] / f);
    ASSERT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == readFile(dirs[1] / f)) << f << " differs between 1 and 2 threads";
    EXPECT_TRUE(a == readFile(dirs[2] / f)) << f << " differs between two directories";
    // No path inside the file.
    EXPECT_EQ(a.find(root.string()), std::string::npos) << f;
  }
}

// The moments file holds, under each channel name, the moment that name says (read by
// name: OpenEXR stores channels sorted by name).
// normal_length: unit normals in every format by default (within the format's
// quantisation), the mean's shorter normals with "mean".
TEST(Stages, NormalsAreUnitLengthUnlessTheMeanIsAsked) {
  const fs::path dir = testing_cli::scratchDir("stages-unit");
  const auto bakeMap = [&](const fs::path& path, const std::string& length, int64_t bits) {
    scene::PitsParams params;
    params.preset = "fig4-brushed";
    params.size = {256, 256};
    params.normalLength = length;
    params.bits = bits;
    params.exrType = "float";
    bake::PitsRequest request;
    request.pits =
        scene::resolvePits(params, {"preset", "size", "normal_length", "bits", "exr_type"});
    request.normalMap = path;
    bake::runPits(request, bake::Progress::none());
    const render::FloatImage img = render::readImage(path);
    double shortest = 1, longest = 1;
    for (size_t t = 0; t < img.pixels.size() / 3; ++t) {
      double l2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double n = 2.0 * img.pixels[3 * t + size_t(c)] - 1;
        l2 += n * n;
      }
      shortest = std::min(shortest, std::sqrt(l2));
      longest = std::max(longest, std::sqrt(l2));
    }
    return std::pair{shortest, longest};
  };
  // The length within the format's rounding of (n + 1)/2: 16-bit, 8-bit PNG, float EXR.
  for (const auto& [name, bits, tolerance] :
       {std::tuple{"u.png", int64_t(16), 6e-5}, std::tuple{"u8.png", int64_t(8), 1.2e-2},
        std::tuple{"u.exr", int64_t(16), 1e-6}}) {
    const auto [lo, hi] = bakeMap(dir / name, "unit", bits);
    EXPECT_GT(lo, 1 - tolerance) << name;
    EXPECT_LT(hi, 1 + tolerance) << name;
  }
  const auto [lo, hi] = bakeMap(dir / "m.exr", "mean", 16);
  EXPECT_LT(lo, 0.9) << "the brushed scratches' texels average normals that spread";
  EXPECT_LT(hi, 1 + 1e-6);
}

TEST(Stages, MomentsReadByChannelNameAreWhatTheNamesSay) {
  const fs::path dir = testing_cli::scratchDir("stages-moments");
  scene::PitsParams params;
  params.size = {40, 40};
  params.count = 30;
  params.radius = {0.03, 0.08, false};
  params.stretch = {1, 2, false};
  params.exrType = "float";
  std::set<std::string> given = {"size", "count", "radius", "stretch", "exr_type"};
  bake::PitsRequest request;
  request.pits = scene::resolvePits(params, given);
  request.moments = dir / "m.exr";
  bake::runPits(request, bake::Progress::none());

  const scene::ResolvedPits& resolved = request.pits;
  scratch::RasterOptions ro = resolved.raster;
  ro.wantMoments = true;
  const scratch::RasterMaps maps =
      scratch::rasterize(scratch::PitField(bake::placePits(resolved, bake::Progress::none())), ro);

  const render::FloatImage m = render::readImage(dir / "m.exr");
  ASSERT_EQ(m.channels, 5);
  // The order the file keeps and a reader by index gets.
  EXPECT_EQ(m.channelNames,
            (std::vector<std::string>{"slope.x", "slope.y", "slope.xx", "slope.xy", "slope.yy"}));
  const auto channel = [&](const std::string& name) {
    for (int c = 0; c < m.channels; ++c)
      if (m.channelNames[size_t(c)] == name) return c;
    ADD_FAILURE() << "no channel " << name;
    return 0;
  };
  const int x = channel("slope.x"), y = channel("slope.y"), xx = channel("slope.xx"),
            yy = channel("slope.yy"), xy = channel("slope.xy");
  size_t differ = 0, nonZero = 0;
  for (size_t t = 0; t < size_t(40 * 40); ++t) {
    const float* p = &m.pixels[5 * t];
    const float* e = &maps.moments[5 * t];  // x, y, xx, yy, xy (scratch/raster.h)
    nonZero += e[2] != 0;
    differ += p[x] != e[0] || p[y] != e[1] || p[xx] != e[2] || p[yy] != e[3] || p[xy] != e[4];
    // E[sx^2] >= E[sx]^2 (up to float rounding): the squares are where their names say.
    EXPECT_GE(p[xx] * (1 + 1e-5f) + 1e-4f, p[x] * p[x]) << t;
    EXPECT_GE(p[yy] * (1 + 1e-5f) + 1e-4f, p[y] * p[y]) << t;
  }
  EXPECT_GT(nonZero, 100u);
  EXPECT_EQ(differ, 0u);
  EXPECT_NE(m.attributes.at("mdfbake:encoding").find("slope.xx = E[sx^2], slope.xy = E[sx sy]"),
            std::string::npos);

  // DirectX: y down flips slope.y and slope.xy, nothing else.
  params.convention = "directx";
  given.insert("convention");
  request.pits = scene::resolvePits(params, given);
  request.moments = dir / "dx.exr";
  bake::runPits(request, bake::Progress::none());
  const render::FloatImage dx = render::readImage(dir / "dx.exr");
  ASSERT_EQ(dx.channelNames, m.channelNames);
  size_t flipped = 0;
  for (size_t t = 0; t < size_t(40 * 40); ++t) {
    const float* g = &m.pixels[5 * t];
    const float* d = &dx.pixels[5 * t];
    ASSERT_EQ(d[x], g[x]) << t;
    ASSERT_EQ(d[y], -g[y]) << t;
    ASSERT_EQ(d[xx], g[xx]) << t;
    ASSERT_EQ(d[xy], -g[xy]) << t;
    ASSERT_EQ(d[yy], g[yy]) << t;
    flipped += g[xy] != 0;
  }
  EXPECT_GT(flipped, 100u);
}

// validate() refuses before anything is computed; an interrupted stage writes nothing.
TEST(Stages, ValidateRefusesAndInterruptedWritesNothing) {
  const fs::path dir = testing_cli::scratchDir("stages-validate");
  bake::PitsRequest r;
  EXPECT_THROW(bake::validate(r), bake::InputError);  // nothing to write
  r.normalMap = dir / "n.jpg";
  EXPECT_THROW(bake::validate(r), bake::InputError);
  r.normalMap = dir / "n.png";
  r.height = dir / "n.png";
  EXPECT_THROW(bake::validate(r), bake::InputError);
  r.height.clear();
  r.moments = dir / "m.png";
  EXPECT_THROW(bake::validate(r), bake::InputError);
  r.moments.clear();
  // The rules between keys are the resolution's, where the parameters enter: the flag
  // named as the command line gives it (cli/params_cli.h resolvePitsFlags).
  scene::PitsParams params;
  params.radius = scene::ParamRange::fixed(0.3);
  params.stretch = scene::ParamRange::fixed(2);
  try {
    scene::resolvePits(params, {"radius", "stretch"});
    ADD_FAILURE() << "no error";
  } catch (const scene::ParamConflict& e) {
    EXPECT_EQ(scene::pitsTable().flagMessage(params, e),
              "--radius 0.3: a pit must fit in half a tile (radius * stretch = 0.3 * 2 = 0.6; "
              "must be < 0.5)");
  }
  params.radius = scene::ParamRange::fixed(0.02);
  params.size = {96, 96};
  r.pits = scene::resolvePits(params, {"radius", "stretch", "size"});
  EXPECT_EQ(bake::outputsOf(r), std::vector<fs::path>{dir / "n.png"});
  EXPECT_NO_THROW(bake::validate(r));

  struct Stop final : bake::Progress {
    std::vector<std::string> steps;
    void step(std::string_view s) override { steps.emplace_back(s); }
    bool update(double) override { return false; }
    void note(std::string_view) override {}
  } stop;
  EXPECT_THROW(bake::runPits(r, stop), bake::Interrupted);
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_FALSE(stop.steps.empty());
  EXPECT_EQ(stop.steps.front(), "placing");

  bake::LutRequest lut{{}, dir / "t.exr"};
  lut.params.deltaRes = 2;
  lut.params.hRes = 4;
  EXPECT_THROW(bake::runLut(lut, stop), bake::Interrupted);
  EXPECT_TRUE(fs::is_empty(dir));
  const bake::StageResult done = bake::runLut(lut, bake::Progress::none());
  EXPECT_EQ(done.wrote, std::vector<fs::path>{dir / "t.exr"});
  EXPECT_EQ(done.summary.at("deltaRes"), 2);
  lut.output = dir / "t.png";
  EXPECT_THROW(bake::validate(lut), bake::InputError);
}

}  // namespace
